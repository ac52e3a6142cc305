//! Canny + distance transform used the way the coarse-to-fine tracker uses them: every model
//! contour point finds its nearest observed edge pixel and the normals are compared.

use std::f32::consts::TAU;

use vision::canny::{CannyParams, angle_between, canny, line_angle_between};
use vision::distance::distance_transform;

use crate::support::disc;

const CENTRE: [f32; 2] = [80.3, 60.7];
const RADIUS: f32 = 30.4;

#[test]
fn canny_edges_of_a_disc_lie_on_its_boundary_with_inward_normals() {
    let image = disc((160, 120), CENTRE, RADIUS, 0.8, 0.2);
    let edges = canny(&image, &CannyParams::default());
    let perimeter = TAU * RADIUS;
    // A thin digital circle has about 0.9 pixels per unit of perimeter; quantised
    // non-maximum suppression thickens diagonal stretches a little.
    let per_length = edges.len() as f32 / perimeter;
    assert!(
        (0.8..1.3).contains(&per_length),
        "{} edge pixels",
        edges.len()
    );
    for p in edges.pixels() {
        let (dx, dy) = (p.x as f32 - CENTRE[0], p.y as f32 - CENTRE[1]);
        assert!(
            (dx.hypot(dy) - RADIUS).abs() <= 1.0,
            "edge pixel {p:?} off the circle"
        );
        // Bright inside: the gradient (dark to bright) points towards the centre.
        let inward = (-dy).atan2(-dx);
        assert!(
            angle_between(p.normal_rad, inward) < 4f32.to_radians(),
            "normal of {p:?}"
        );
    }
}

#[test]
fn model_points_find_edge_pixels_with_agreeing_normals() {
    let image = disc((160, 120), CENTRE, RADIUS, 0.8, 0.2);
    let edges = canny(&image, &CannyParams::default());
    let transform = distance_transform(edges.mask());
    // A model contour 2.5 px outside the observed one, as after a small pose error.
    let offset = 2.5;
    for i in 0..72 {
        let angle = i as f32 * TAU / 72.0;
        let model = [
            CENTRE[0] + (RADIUS + offset) * angle.cos(),
            CENTRE[1] + (RADIUS + offset) * angle.sin(),
        ];
        let pixel = (model[0].round() as usize, model[1].round() as usize);
        let distance = transform.distance_at(pixel.0, pixel.1);
        assert!(
            (distance - offset).abs() <= 1.2,
            "distance {distance} at angle {angle}"
        );
        let (nx, ny) = transform
            .nearest_at(pixel.0, pixel.1)
            .expect("the disc has edges");
        let normal = edges
            .normal_at(nx, ny)
            .expect("nearest feature is an edge pixel");
        // The model normal (radial) agrees with the observed one within the tracker's 8 degrees.
        assert!(
            line_angle_between(normal, angle) < 8f32.to_radians(),
            "normal {normal} vs model {angle}"
        );
    }
}
