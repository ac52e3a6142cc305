//! The gesture lexicon's recordings as seated-user scenarios (issue 12's end-to-end protocol).
//!
//! Each recording (`gestures::Sample`: both hands' centroids per frame in the user frame) becomes
//! a scenario built in memory from one of the seated-user scenes of issue 11
//! (`scenarios/seated/seated_<body>_cup.toml`: the same wheelchair, room, lights, RGB-D camera
//! and `[targets]`), its `[motion]` replaced: the rest keyframe of that scene, then **one `reach`
//! script per hand per frame** whose window ends on the frame, so that at every frame time the
//! hand-centre keypoint (`right_hand_centre` / `left_hand_centre`: the palm centre) sits on the
//! recording's position (inverse kinematics of the four arm joints at load time, within the
//! scene crate's 1 mm reach tolerance). Reach scripts rather than our own per-frame inverse
//! kinematics: the scene crate's validator solves them, warm-started from the previous frame,
//! refuses an unreachable target with the script's index, and the plausibility check sees the
//! motion; the text is an ordinary scenario (`artrack run` could load it). Frame 0 is the scene's
//! rest pose (the recording's frame-0 tremor, under 2 mm, is not rendered).
//!
//! Bodies: subjects `0..n-2` of the lexicon are played by the test bodies s1, s2, s3 in turn,
//! the impaired subjects by s4 (the reduced-range body); the skin model's training bodies t1,
//! t2 are never used.
//!
//! Frames ([`UserFrame`]): the seated user faces world +x with the left arm at +y and z up, so
//! user (x right, y up, z forward) = (-y, z, x) of the world. A recording's positions are
//! displacements from the lexicon's armrest positions; each hand is driven to its own rendered
//! rest position plus that displacement **scaled by the body's size** `k` (its upper arm over
//! the 0.28 m of the scale-1 body s1; s2 is 0.92, s3 1.08): a smaller body performs the same
//! gesture proportionally smaller. The lexicon's gesture space is not bounded by an arm: a
//! target farther from the shoulder than [`REACH_FRACTION`] of the arm's length is pulled in
//! along the line from the shoulder (counted and reported; mostly the far side of large
//! subjects' horizontal circles), as a person would fall short of it. Tracked world
//! positions come back through the inverse map: the same rotation, the origin between the two
//! hands' offsets, divided by `k`, so the recogniser sees the lexicon's units. What is left is
//! a constant offset per hand (armrest spacing, blob centroid vs palm centre), which velocity
//! features do not see.

use anyhow::{Context, Result, anyhow, bail};
use gestures::Sample;
use gestures::lexicon::{REST_LEFT_M, REST_RIGHT_M};
use scene::Scenario;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The seated-user bodies of issue 11 that play the lexicon's subjects (test subjects only).
pub const ABLE_BODIES: [&str; 3] = ["s1", "s2", "s3"];
/// The reduced-range body that plays the impaired subjects.
pub const IMPAIRED_BODY: &str = "s4";

/// Upper-arm length of the scale-1 body (s1), m (scenarios/seated/generate.py: 0.28 k).
const UPPER_ARM_M: f64 = 0.28;

/// A hand target farther from its shoulder than this share of the arm's length (shoulder to
/// elbow to hand centre) is pulled in along the line from the shoulder: the lexicon's space
/// is not bounded by an arm, and near full extension the reach solver stalls.
pub const REACH_FRACTION: f64 = 0.95;

/// Rotation of the user frame in the world: `user = R world`.
const USER_FROM_WORLD: [[f64; 3]; 3] = [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]];

fn rotate(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

fn transpose(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The two hands, in the lexicon's order of channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hand {
    /// The performing hand.
    Right,
    /// The resting hand.
    Left,
}

impl Hand {
    /// Both, right first.
    pub const BOTH: [Hand; 2] = [Hand::Right, Hand::Left];

    /// Prefix of the body's link, joint and keypoint names, and the tracker's target label.
    pub fn side(self) -> &'static str {
        match self {
            Hand::Right => "right",
            Hand::Left => "left",
        }
    }

    /// The lexicon's armrest position of this hand (user frame, m).
    fn rest_user_m(self) -> [f64; 3] {
        match self {
            Hand::Right => REST_RIGHT_M,
            Hand::Left => REST_LEFT_M,
        }
    }
}

/// Where the user frame sits in one body's world, from its rendered rest pose.
#[derive(Clone, Debug, PartialEq)]
pub struct UserFrame {
    /// Each hand centre at rest (world, m), right first.
    rest_world_m: [[f64; 3]; 2],
    /// The user frame's origin in the world (m): the mean of the two hands' offsets.
    origin_world_m: [f64; 3],
    /// World metres per lexicon metre (the body's size).
    scale: f64,
}

impl UserFrame {
    fn new(rest_world_m: [[f64; 3]; 2], scale: f64) -> Self {
        let world_from_user = transpose(&USER_FROM_WORLD);
        let offset = |h: Hand, w: [f64; 3]| {
            sub(
                w,
                rotate(&world_from_user, h.rest_user_m().map(|v| scale * v)),
            )
        };
        let (r, l) = (
            offset(Hand::Right, rest_world_m[0]),
            offset(Hand::Left, rest_world_m[1]),
        );
        Self {
            rest_world_m,
            origin_world_m: [0, 1, 2].map(|i| 0.5 * (r[i] + l[i])),
            scale,
        }
    }

    /// Where `hand` must be (world, m) to perform the recording's position `user_m`: its rest
    /// position plus the recording's displacement from the lexicon's armrest, scaled to the
    /// body.
    pub fn hand_target_world(&self, hand: Hand, user_m: [f64; 3]) -> [f64; 3] {
        let rest = self.rest_world_m[hand as usize];
        let displacement = sub(user_m, hand.rest_user_m()).map(|v| self.scale * v);
        add(rest, rotate(&transpose(&USER_FROM_WORLD), displacement))
    }

    /// A tracked world position (m) in the user frame (lexicon metres).
    pub fn user_from_world(&self, world_m: [f64; 3]) -> [f64; 3] {
        rotate(&USER_FROM_WORLD, sub(world_m, self.origin_world_m)).map(|v| v / self.scale)
    }
}

/// How one hand is driven: the link and point that reach, and the joints that move.
#[derive(Clone, Debug)]
struct HandRig {
    link: String,
    point_in_link: [f64; 3],
    joints: [String; 4],
    /// The shoulder (world, m).
    shoulder_world_m: [f64; 3],
    /// Farthest a target may be from the shoulder (m).
    reach_m: f64,
}

impl HandRig {
    /// `target` pulled into reach, and whether it had to be.
    fn within_reach(&self, target: [f64; 3]) -> ([f64; 3], bool) {
        let d = sub(target, self.shoulder_world_m);
        let r = norm(d);
        if r <= self.reach_m {
            (target, false)
        } else {
            let k = self.reach_m / r;
            (add(self.shoulder_world_m, d.map(|v| k * v)), true)
        }
    }
}

/// One seated-user body as a scenario template.
#[derive(Clone, Debug)]
pub struct SeatedBody {
    /// Body name (s1..s4).
    pub name: String,
    /// The template's tables without `[motion]`, the model named by its file name.
    table: Table,
    /// The body's model file (URDF), resolved.
    model_file: PathBuf,
    /// The model's name (what trackers declare they support).
    pub model_name: String,
    /// The template's `[motion]` without scripts and with its first keyframe only (rest).
    rest_motion: Table,
    rigs: [HandRig; 2],
    /// The user frame of this body.
    pub frame: UserFrame,
    /// Where the template was read.
    path: PathBuf,
}

fn keypoint<'m>(model: &'m kinematics::Model, name: &str) -> Result<&'m kinematics::Keypoint> {
    model
        .keypoints()
        .iter()
        .find(|k| k.name == name)
        .ok_or_else(|| anyhow!("model {} has no keypoint {name}", model.name()))
}

fn table_mut<'a>(t: &'a mut Table, key: &str, path: &Path) -> Result<&'a mut Table> {
    t.get_mut(key)
        .and_then(Value::as_table_mut)
        .ok_or_else(|| anyhow!("{}: no [{key}] table", path.display()))
}

impl SeatedBody {
    /// Reads `seated_<name>_cup.toml` of `dir` and renders nothing: the rest pose comes from a
    /// one-frame scenario of it. Cameras are set to `resolution` (the field of view is kept, so
    /// the intrinsics scale with it).
    pub fn load(dir: &Path, name: &str, resolution: [u32; 2]) -> Result<Self> {
        let path = dir.join(format!("seated_{name}_cup.toml"));
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading the seated-user scene {}", path.display()))?;
        let mut table: Table =
            toml::from_str(&text).with_context(|| format!("parsing {} as TOML", path.display()))?;
        let mut motion = table
            .remove("motion")
            .and_then(|m| m.as_table().cloned())
            .ok_or_else(|| anyhow!("{}: no [motion] table", path.display()))?;
        motion.remove("script");
        let rest = motion
            .get("keyframe")
            .and_then(Value::as_array)
            .and_then(|k| k.first())
            .cloned()
            .ok_or_else(|| anyhow!("{}: no [[motion.keyframe]]", path.display()))?;
        motion.insert("keyframe".into(), Value::Array(vec![rest]));
        for camera in table
            .get_mut("camera")
            .and_then(Value::as_array_mut)
            .ok_or_else(|| anyhow!("{}: no [[camera]]", path.display()))?
        {
            if let Some(c) = camera.as_table_mut() {
                c.insert(
                    "resolution".into(),
                    Value::Array(resolution.map(|v| Value::Integer(v.into())).to_vec()),
                );
            }
        }
        let mut body = Self {
            name: name.to_owned(),
            table,
            rest_motion: motion,
            rigs: Hand::BOTH.map(|h| HandRig {
                link: String::new(),
                point_in_link: [0.0; 3],
                joints: ["shoulder_flex", "shoulder_abd", "shoulder_rot", "elbow"]
                    .map(|j| format!("{}_{j}", h.side())),
                shoulder_world_m: [0.0; 3],
                reach_m: 0.0,
            }),
            frame: UserFrame::new([[0.0; 3]; 2], 1.0),
            model_file: PathBuf::new(),
            model_name: String::new(),
            path,
        };
        body.calibrate()?;
        Ok(body)
    }

    /// Loads the rest pose (one frame), notes the model file (scenarios name it by its file
    /// name: [`SeatedBody::install_model`] puts a copy beside them), and reads each hand
    /// centre's link, point and rest position.
    fn calibrate(&mut self) -> Result<()> {
        let text = self.text("rest", 1, 1, &[])?;
        let scenario = Scenario::from_toml(&self.path, &text)
            .with_context(|| format!("the rest pose of {}", self.path.display()))?;
        self.model_file = scenario.model_path().to_path_buf();
        let file_name = self
            .model_file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| anyhow!("model path {} has no file name", self.model_file.display()))?;
        table_mut(&mut self.table, "body", &self.path)?
            .insert("model".into(), Value::String(file_name));
        let model = scenario.model();
        self.model_name = model.name().to_owned();
        let state = scenario
            .sequence()
            .frames
            .first()
            .map(|f| f.state.clone())
            .ok_or_else(|| anyhow!("{}: the rest pose has no frame", self.path.display()))?;
        let poses = model.forward(&state)?;
        let keypoint_world = |name: &str| -> Result<[f64; 3]> {
            let k = keypoint(model, name)?;
            let p = poses.world_from_link(k.link) * k.point_in_link;
            Ok([p.x, p.y, p.z])
        };
        let upper_arm = sub(
            keypoint_world("right_elbow")?,
            keypoint_world("right_shoulder")?,
        );
        let scale = norm(upper_arm) / UPPER_ARM_M;
        let mut rest = [[0.0; 3]; 2];
        for (h, hand) in Hand::BOTH.iter().enumerate() {
            let name = format!("{}_hand_centre", hand.side());
            let k = keypoint(model, &name)?;
            rest[h] = keypoint_world(&name)?;
            let side = hand.side();
            let shoulder = keypoint_world(&format!("{side}_shoulder"))?;
            let elbow = keypoint_world(&format!("{side}_elbow"))?;
            let rig = &mut self.rigs[h];
            rig.shoulder_world_m = shoulder;
            rig.reach_m = REACH_FRACTION * (norm(sub(elbow, shoulder)) + norm(sub(rest[h], elbow)));
            rig.link = model.link(k.link).name.clone();
            rig.point_in_link = [k.point_in_link.x, k.point_in_link.y, k.point_in_link.z];
        }
        self.frame = UserFrame::new(rest, scale);
        Ok(())
    }

    /// Copies the body's model file into `dir`, where its scenarios are written (a scenario
    /// names its model relative to its own folder or the repository's `robots/`), and returns
    /// the copy's path.
    pub fn install_model(&self, dir: &Path) -> Result<PathBuf> {
        let to = dir.join(self.model_file.file_name().unwrap_or_default());
        std::fs::copy(&self.model_file, &to).with_context(|| {
            format!("copying {} to {}", self.model_file.display(), to.display())
        })?;
        Ok(to)
    }

    /// Scenario text: the template with `name`, `frames`, `seed` and the given scripts.
    fn text(&self, name: &str, frames: usize, seed: u64, scripts: &[Value]) -> Result<String> {
        let mut table = self.table.clone();
        table.insert("name".into(), Value::String(name.to_owned()));
        table.insert(
            "description".into(),
            Value::String(format!(
                "gesture recording {name} performed by seated user {} (artrack gestures)",
                self.name
            )),
        );
        table.insert("frames".into(), Value::Integer(i64::try_from(frames)?));
        table.insert(
            "seed".into(),
            Value::Integer(i64::try_from(seed).context("a scenario seed must fit in 63 bits")?),
        );
        let mut motion = self.rest_motion.clone();
        if !scripts.is_empty() {
            motion.insert("script".into(), Value::Array(scripts.to_vec()));
        }
        table.insert("motion".into(), Value::Table(motion));
        Ok(toml::to_string(&table)?)
    }

    /// The reach of `hand` to `user_m` over the frame interval ending at `frame`, and whether
    /// its target had to be pulled into reach.
    fn reach(&self, hand: Hand, user_m: [f64; 3], frame: usize, rate_hz: f64) -> (Value, bool) {
        let rig = &self.rigs[hand as usize];
        let (target, pulled) = rig.within_reach(self.frame.hand_target_world(hand, user_m));
        let floats = |v: [f64; 3]| Value::Array(v.map(Value::Float).to_vec());
        let mut t = Table::new();
        t.insert("type".into(), Value::String("reach".into()));
        t.insert("link".into(), Value::String(rig.link.clone()));
        t.insert("point".into(), floats(rig.point_in_link));
        t.insert("target_xyz".into(), floats(target));
        t.insert(
            "joints".into(),
            Value::Array(rig.joints.iter().cloned().map(Value::String).collect()),
        );
        t.insert("start_s".into(), Value::Float((frame - 1) as f64 / rate_hz));
        t.insert("duration_s".into(), Value::Float(1.0 / rate_hz));
        (Value::Table(t), pulled)
    }

    /// The scenario text of `sample` (its noise seed `seed`, its name `name`), and how many
    /// hand targets were pulled into reach.
    pub fn scenario_text(&self, sample: &Sample, name: &str, seed: u64) -> Result<(String, usize)> {
        let t = &sample.trajectory;
        if t.is_empty() {
            bail!("recording {name} has no frame");
        }
        let mut scripts = Vec::with_capacity(2 * t.len());
        let mut pulled = 0;
        for frame in 1..t.len() {
            for (hand, p) in [
                (Hand::Right, t.right_m[frame]),
                (Hand::Left, t.left_m[frame]),
            ] {
                let (script, moved) = self.reach(hand, p, frame, t.rate_hz);
                scripts.push(script);
                pulled += usize::from(moved);
            }
        }
        let mut text = self.text(name, t.len(), seed, &scripts)?;
        text.insert_str(
            0,
            &format!(
                "# Written by `artrack gestures` from {} (generated; not kept in git).\n",
                self.path.display()
            ),
        );
        Ok((text, pulled))
    }
}

/// The bodies that play the lexicon's subjects.
#[derive(Clone, Debug)]
pub struct SeatedScenes {
    able: Vec<SeatedBody>,
    impaired: SeatedBody,
}

impl SeatedScenes {
    /// Loads the bodies' templates from `dir` (normally `scenarios/seated`).
    pub fn load(dir: &Path, resolution: [u32; 2]) -> Result<Self> {
        Ok(Self {
            able: ABLE_BODIES
                .iter()
                .map(|b| SeatedBody::load(dir, b, resolution))
                .collect::<Result<_>>()?,
            impaired: SeatedBody::load(dir, IMPAIRED_BODY, resolution)?,
        })
    }

    /// The body model's name (every body has the same topology and name).
    pub fn model_name(&self) -> &str {
        &self.impaired.model_name
    }

    /// Every body.
    pub fn bodies(&self) -> impl Iterator<Item = &SeatedBody> {
        self.able.iter().chain(std::iter::once(&self.impaired))
    }

    /// The body that plays `subject` (impaired subjects: the reduced-range body).
    pub fn body(&self, subject: usize, impaired: bool) -> &SeatedBody {
        if impaired {
            &self.impaired
        } else {
            &self.able[subject % self.able.len()]
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use gestures::{Gesture, LexiconConfig};

    /// The repository's seated-user scenes.
    pub(crate) fn seated_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/seated")
    }

    /// The scene's hand centres sit on the recording's positions at every frame after the
    /// first (the reach tolerance is 1 mm; frame 0 is the rest pose).
    #[test]
    fn scenario_puts_the_hand_centres_on_the_recording() {
        let scenes = SeatedScenes::load(&seated_dir(), [320, 240]).expect("scenes");
        let lexicon = LexiconConfig::default();
        let sample =
            gestures::lexicon::generate_sample(&lexicon, Gesture::Clockwise, 9, 0).expect("sample");
        let end = sample.motion_frames.0 + 12;
        let short = Sample {
            trajectory: sample.trajectory.slice(0, end),
            ..sample.clone()
        };
        let body = scenes.body(9, true);
        assert_eq!(body.name, IMPAIRED_BODY);
        assert_eq!(scenes.body(4, false).name, "s2");
        let (text, pulled) = body.scenario_text(&short, "gesture_test", 7).expect("text");
        assert_eq!(
            pulled, 0,
            "an impaired subject's small gesture is within reach"
        );
        let scenario = Scenario::from_toml(&body.path, &text).expect("valid scenario");
        assert_eq!(scenario.frames(), end);
        let model = scenario.model();
        for hand in Hand::BOTH {
            let name = format!("{}_hand_centre", hand.side());
            let k = model
                .keypoints()
                .iter()
                .position(|k| k.name == name)
                .unwrap_or_else(|| panic!("keypoint {name}"));
            let positions = match hand {
                Hand::Right => &short.trajectory.right_m,
                Hand::Left => &short.trajectory.left_m,
            };
            for (f, truth) in scenario.sequence().frames.iter().enumerate().skip(1) {
                let want = body.frame.hand_target_world(hand, positions[f]);
                let got = truth.keypoints_world[k];
                let miss = ((got.x - want[0]).powi(2)
                    + (got.y - want[1]).powi(2)
                    + (got.z - want[2]).powi(2))
                .sqrt();
                assert!(miss < 1.5e-3, "{name} frame {f}: {miss} m off");
            }
        }
        assert!(text.contains("resolution = [320, 240]"), "{text}");
    }

    #[test]
    fn user_and_world_frames_agree() {
        let frame = UserFrame::new([[0.3, -0.2, 0.6], [0.3, 0.22, 0.6]], 1.0);
        // Up in the user frame is up in the world; right is world -y; forward is world +x.
        let up = frame.hand_target_world(Hand::Right, add(REST_RIGHT_M, [0.0, 0.1, 0.0]));
        assert!((up[2] - 0.7).abs() < 1e-12 && (up[0] - 0.3).abs() < 1e-12);
        let right = frame.hand_target_world(Hand::Right, add(REST_RIGHT_M, [0.1, 0.0, 0.0]));
        assert!((right[1] + 0.3).abs() < 1e-12);
        let forward = frame.hand_target_world(Hand::Left, add(REST_LEFT_M, [0.0, 0.0, 0.1]));
        assert!((forward[0] - 0.4).abs() < 1e-12);
        // A rigid map: displacements come back unchanged.
        let a = frame.user_from_world(up);
        let b = frame.user_from_world(frame.hand_target_world(Hand::Right, REST_RIGHT_M));
        let d = sub(a, b);
        assert!(d[0].abs() < 1e-12 && (d[1] - 0.1).abs() < 1e-12 && d[2].abs() < 1e-12);
        // A smaller body moves less in the world and comes back at the lexicon's size.
        let small = UserFrame::new([[0.3, -0.2, 0.6], [0.3, 0.22, 0.6]], 0.5);
        let up = small.hand_target_world(Hand::Right, add(REST_RIGHT_M, [0.0, 0.1, 0.0]));
        assert!((up[2] - 0.65).abs() < 1e-12);
        let rest = small.hand_target_world(Hand::Right, REST_RIGHT_M);
        let d = sub(small.user_from_world(up), small.user_from_world(rest));
        assert!((d[1] - 0.1).abs() < 1e-12);
    }

    /// Every recording of the full size (10 subjects x 10 gestures x 10 repetitions) builds a
    /// valid scenario: every reach within tolerance, the motion
    /// plausible.
    #[test]
    #[ignore = "validates 1000 scenarios of ~300 reaches each: minutes in the dev profile; run with --release -- --ignored"]
    fn every_recording_of_the_default_size_is_reachable() {
        let scenes = SeatedScenes::load(&seated_dir(), [320, 240]).expect("scenes");
        let lexicon = LexiconConfig::default();
        for sample in gestures::lexicon::generate(&lexicon).expect("samples") {
            let body = scenes.body(sample.subject, lexicon.profile(sample.subject).impaired);
            let name = format!(
                "g{}_{}_{}",
                sample.subject,
                sample.gesture.id(),
                sample.repetition
            );
            let (text, _) = body.scenario_text(&sample, &name, 1).expect("text");
            if let Err(e) = Scenario::from_toml(&body.path, &text) {
                panic!("{name} on body {}: {e}", body.name);
            }
        }
    }
}
