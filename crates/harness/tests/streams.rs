//! Frame streams of the scene source: the seeds of a scenario share each window's clean
//! renders, and every seed still sees, frame for frame, what it sees rendered alone.

use harness::{FrameStream, SceneSource, SequenceSource, Suite};
use track_api::Observation;

/// Reads `streams` in lockstep, `window` frames at a time, as the runner does.
fn read_in_lockstep(
    mut streams: Vec<Box<dyn FrameStream + '_>>,
    window: usize,
) -> Vec<Vec<Observation>> {
    let mut read = vec![Vec::new(); streams.len()];
    loop {
        let mut any = false;
        for (stream, frames) in streams.iter_mut().zip(&mut read) {
            let next = stream.next_frames(window).unwrap_or_else(|e| panic!("{e}"));
            any |= !next.is_empty();
            frames.extend(next);
        }
        if !any {
            return read;
        }
    }
}

fn same_observation(a: &Observation, b: &Observation, what: &str) {
    assert_eq!((a.frame, a.time_s), (b.frame, b.time_s), "{what}");
    assert_eq!(a.views.len(), b.views.len(), "{what}");
    for (va, vb) in a.views.iter().zip(&b.views) {
        assert!(va.depth == vb.depth, "{what}: depth differs");
        assert!(va.colour == vb.colour, "{what}: colour differs");
        assert!(va.grey == vb.grey, "{what}: grey differs");
    }
    // Debug prints every float exactly (shortest round trip), NaN as NaN
    assert_eq!(
        format!("{:?}", a.detections),
        format!("{:?}", b.detections),
        "{what}: detections differ"
    );
}

#[test]
fn seeds_sharing_clean_renders_see_what_each_sees_alone() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    // Kinect-v1 depth noise and colour noise (one camera), and two cameras
    let text = "frames = 5\noverlays = false\n\
                [[scenario]]\npath = \"kuka_occluded_bottle.toml\"\n\
                [[scenario]]\npath = \"hand27_two_cameras_noisy.toml\"\n";
    let suite =
        Suite::parse(text, &root.join("streams-suite.toml")).unwrap_or_else(|e| panic!("{e}"));
    let source = SceneSource::load(&suite, None, None).unwrap_or_else(|e| panic!("{e}"));
    for (index, scenario) in source.scenarios().iter().enumerate() {
        let seeds: Vec<u64> = (0..3).map(|k| scenario.base_seed + k).collect();
        let streams = source
            .open_seeds(index, &seeds)
            .unwrap_or_else(|e| panic!("{e}"));
        let shared = read_in_lockstep(streams, 2);
        for (seed, frames) in seeds.iter().zip(&shared) {
            let alone = source
                .render(index, *seed)
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                frames.len(),
                alone.frames(),
                "{} seed {seed}",
                scenario.name
            );
            for (a, b) in frames.iter().zip(&alone.observations) {
                let what = format!("{} seed {seed} frame {}", scenario.name, a.frame);
                same_observation(a, b, &what);
            }
        }
        // the seed still reaches the sensor noise (depth, colour or both)
        let images = |k: usize| {
            let v = &shared[k][0].views[0];
            (v.depth.clone(), v.colour.clone())
        };
        assert!(
            images(0) != images(1),
            "{}: seeds 0 and 1 share their noise",
            scenario.name
        );
    }
}
