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
//! rest position plus that displacement. Tracked world positions come back through one rigid
//! map (the same rotation, the origin between the two hands' offsets); what is left is a
//! constant offset per hand (armrest spacing, blob centroid vs palm centre), which velocity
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
}

impl UserFrame {
    fn new(rest_world_m: [[f64; 3]; 2]) -> Self {
        let world_from_user = transpose(&USER_FROM_WORLD);
        let offset = |h: Hand, w: [f64; 3]| sub(w, rotate(&world_from_user, h.rest_user_m()));
        let (r, l) = (
            offset(Hand::Right, rest_world_m[0]),
            offset(Hand::Left, rest_world_m[1]),
        );
        Self {
            rest_world_m,
            origin_world_m: [0, 1, 2].map(|i| 0.5 * (r[i] + l[i])),
        }
    }

    /// Where `hand` must be (world, m) to perform the recording's position `user_m`: its rest
    /// position plus the recording's displacement from the lexicon's armrest.
    pub fn hand_target_world(&self, hand: Hand, user_m: [f64; 3]) -> [f64; 3] {
        let rest = self.rest_world_m[hand as usize];
        add(
            rest,
            rotate(
                &transpose(&USER_FROM_WORLD),
                sub(user_m, hand.rest_user_m()),
            ),
        )
    }

    /// A tracked world position (m) in the user frame (m).
    pub fn user_from_world(&self, world_m: [f64; 3]) -> [f64; 3] {
        rotate(&USER_FROM_WORLD, sub(world_m, self.origin_world_m))
    }
}

/// How one hand is driven: the link and point that reach, and the joints that move.
#[derive(Clone, Debug)]
struct HandRig {
    link: String,
    point_in_link: [f64; 3],
    joints: [String; 4],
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
    /// The template's `[motion]` without scripts and with its first keyframe only (rest).
    rest_motion: Table,
    rigs: [HandRig; 2],
    /// The user frame of this body.
    pub frame: UserFrame,
    /// Where the template was read.
    path: PathBuf,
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
            }),
            frame: UserFrame::new([[0.0; 3]; 2]),
            model_file: PathBuf::new(),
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
        let state = scenario
            .sequence()
            .frames
            .first()
            .map(|f| f.state.clone())
            .ok_or_else(|| anyhow!("{}: the rest pose has no frame", self.path.display()))?;
        let poses = model.forward(&state)?;
        let mut rest = [[0.0; 3]; 2];
        for (h, hand) in Hand::BOTH.iter().enumerate() {
            let name = format!("{}_hand_centre", hand.side());
            let k = model
                .keypoints()
                .iter()
                .find(|k| k.name == name)
                .ok_or_else(|| anyhow!("model {} has no keypoint {name}", model.name()))?;
            let p = poses.world_from_link(k.link) * k.point_in_link;
            rest[h] = [p.x, p.y, p.z];
            let rig = &mut self.rigs[h];
            rig.link = model.link(k.link).name.clone();
            rig.point_in_link = [k.point_in_link.x, k.point_in_link.y, k.point_in_link.z];
        }
        self.frame = UserFrame::new(rest);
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

    /// The reach of `hand` to `user_m` over the frame interval ending at `frame`.
    fn reach(&self, hand: Hand, user_m: [f64; 3], frame: usize, rate_hz: f64) -> Value {
        let rig = &self.rigs[hand as usize];
        let floats = |v: [f64; 3]| Value::Array(v.map(Value::Float).to_vec());
        let mut t = Table::new();
        t.insert("type".into(), Value::String("reach".into()));
        t.insert("link".into(), Value::String(rig.link.clone()));
        t.insert("point".into(), floats(rig.point_in_link));
        t.insert(
            "target_xyz".into(),
            floats(self.frame.hand_target_world(hand, user_m)),
        );
        t.insert(
            "joints".into(),
            Value::Array(rig.joints.iter().cloned().map(Value::String).collect()),
        );
        t.insert("start_s".into(), Value::Float((frame - 1) as f64 / rate_hz));
        t.insert("duration_s".into(), Value::Float(1.0 / rate_hz));
        Value::Table(t)
    }

    /// The scenario text of `sample` (its noise seed `seed`, its name `name`).
    pub fn scenario_text(&self, sample: &Sample, name: &str, seed: u64) -> Result<String> {
        let t = &sample.trajectory;
        if t.is_empty() {
            bail!("recording {name} has no frame");
        }
        let mut scripts = Vec::with_capacity(2 * t.len());
        for frame in 1..t.len() {
            scripts.push(self.reach(Hand::Right, t.right_m[frame], frame, t.rate_hz));
            scripts.push(self.reach(Hand::Left, t.left_m[frame], frame, t.rate_hz));
        }
        let mut text = self.text(name, t.len(), seed, &scripts)?;
        text.insert_str(
            0,
            &format!(
                "# Written by `artrack gestures` from {} (generated; not kept in git).\n",
                self.path.display()
            ),
        );
        Ok(text)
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
mod tests {
    use super::*;

    #[test]
    fn user_and_world_frames_agree() {
        let frame = UserFrame::new([[0.3, -0.2, 0.6], [0.3, 0.22, 0.6]]);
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
    }
}
