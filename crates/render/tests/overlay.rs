//! Overlays draw where the geometry is, and save as PNG.

use render::overlay::{Marker, Overlay};
use render::reference::ReferenceScene;
use render::scene::link_of_label;
use render::{RenderOptions, Renderer};
use vision::Rgb8;

#[test]
fn wireframe_and_contours_land_on_the_body_and_keypoints_on_their_pixels() {
    let r = ReferenceScene::kuka(&crate::common::robots()).expect("loads");
    let mut body = Vec::new();
    r.body_instances(&r.state, &mut body).expect("valid");
    let mut renderer = Renderer::new(640, 480);
    let frame = renderer
        .render(
            &r.camera,
            &crate::common::scene(body.clone()),
            &r.lighting,
            &RenderOptions::ALL,
        )
        .clone();
    let black = Rgb8::new(640, 480, [0; 3]);
    let green = [0, 255, 0];

    let mut wire = Overlay::new(&black).expect("size");
    wire.draw_wireframe(&r.camera, &body, green, 1.0);
    let wire = wire.to_rgb8();
    let (mut on_body, mut drawn) = (0usize, 0usize);
    for (px, l) in wire.as_slice().iter().zip(frame.labels.as_slice()) {
        if px[1] > 128 {
            drawn += 1;
            on_body += usize::from(*l != 0);
        }
    }
    assert!(drawn > 1000, "{drawn} wireframe pixels");
    // Lines are drawn with anti-aliasing one pixel wide, so a few pixels spill over edges.
    assert!(
        on_body as f64 > 0.9 * drawn as f64,
        "{on_body} of {drawn} on the body"
    );

    let mut contour = Overlay::new(&black).expect("size");
    contour.draw_label_contour(&frame.labels, |l| link_of_label(l).is_some(), green);
    let contour = contour.to_rgb8();
    for y in 1..479 {
        for x in 1..639 {
            if contour.at(x, y)[1] == 255 {
                assert!(*frame.labels.at(x, y) != 0);
                let neighbours = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)];
                assert!(neighbours.iter().any(|&(a, b)| *frame.labels.at(a, b) == 0));
            }
        }
    }

    let mut marks = Overlay::new(&black).expect("size");
    marks.draw_keypoints(
        &[[100.0, 200.0], [f64::NAN, 3.0]],
        [255, 0, 0],
        Marker::Square,
        5.0,
    );
    let marks = marks.to_rgb8();
    assert_eq!(marks.at(100, 200)[0], 255);
    assert_eq!(marks.at(110, 200)[0], 0);
    let path = tempfile::Builder::new()
        .suffix(".png")
        .tempfile()
        .expect("temporary file")
        .into_temp_path();
    Overlay::new(&marks)
        .expect("size")
        .save_png(&path)
        .expect("writes");
    let back = tiny_skia::Pixmap::load_png(&path).expect("reads back");
    assert_eq!((back.width(), back.height()), (640, 480));
    std::fs::remove_file(&path).ok();
    assert!(Overlay::new(&Rgb8::new(0, 0, [0; 3])).is_err());
}
