//! The 3D-mouse application (section 6.1): the reduced hand on a table drives a "mouse pole".
//!
//! [`MouseMapping`] turns a `mouse_hand` state into a [`MouseState`]: the pole's base is the
//! palm position on the table (the planar base's x and y), its height is the first finger's tip
//! above the table (the table-plane z of keypoint `index_tip` minus the tip's radius: the lowest
//! point of the tip; with the table at world z = 0 this is the world z), and the thumb and
//! fourth finger abductions are buttons, pressed beyond a threshold from their rest angle. The
//! paper's "simple scaling and coordinate change" is the identity here (metres in, metres out).
//!
//! The coupling analysis, which compares estimated with true mouse states, lives in the
//! harness (`harness::mouse`), the one room that holds estimates and truth side by side.

use crate::error::DigitEyesError;
use kinematics::{LinkId, Model, Pose, ShapeKind, StateError};
use nalgebra::Point3;

/// Names and thresholds of the mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct MouseConfig {
    /// The keypoint at the first finger's tip centre.
    pub tip_keypoint: String,
    /// The thumb's abduction joint (a button).
    pub thumb_joint: String,
    /// The fourth finger's abduction joint (a button).
    pub fourth_joint: String,
    /// Thumb angle at rest (rad).
    pub thumb_rest_rad: f64,
    /// Fourth-finger angle at rest (rad).
    pub fourth_rest_rad: f64,
    /// A button is pressed when its angle is more than this from rest (rad).
    pub button_threshold_rad: f64,
}

impl Default for MouseConfig {
    /// `mouse_hand.dh.toml`'s names, rest at 0 and a 15 degree threshold (our choice: the
    /// paper gives no value).
    fn default() -> Self {
        Self {
            tip_keypoint: "index_tip".into(),
            thumb_joint: "thumb_abd".into(),
            fourth_joint: "little_abd".into(),
            thumb_rest_rad: 0.0,
            fourth_rest_rad: 0.0,
            button_threshold_rad: 15f64.to_radians(),
        }
    }
}

/// The 3-D cursor the hand controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseState {
    /// Pole base on the table (table-plane x, y; m).
    pub base_m: [f64; 2],
    /// Pole height: the tip's lowest point above the table (m).
    pub height_m: f64,
    /// Thumb abduction (rad).
    pub thumb_rad: f64,
    /// Fourth-finger abduction (rad).
    pub fourth_rad: f64,
    /// Thumb button.
    pub thumb_pressed: bool,
    /// Fourth-finger button.
    pub fourth_pressed: bool,
}

/// The mapping from a mouse-hand state to a [`MouseState`], resolved against a model.
#[derive(Clone, Debug, PartialEq)]
pub struct MouseMapping {
    config: MouseConfig,
    tip_link: LinkId,
    tip_in_link: Point3<f64>,
    tip_radius_m: f64,
    thumb: usize,
    fourth: usize,
    table_from_world: Pose,
}

impl MouseMapping {
    /// Resolves `config`'s names in `model` (a planar-base hand such as `mouse_hand`).
    pub fn new(model: &Model, config: MouseConfig) -> Result<Self, DigitEyesError> {
        let missing = |kind, name: &str, fix: &str| DigitEyesError::MouseModel {
            model: model.name().to_string(),
            kind,
            name: name.to_string(),
            fix: fix.to_string(),
        };
        let keypoint = model
            .keypoints()
            .iter()
            .find(|k| k.name == config.tip_keypoint)
            .ok_or_else(|| {
                missing(
                    "keypoint",
                    &config.tip_keypoint,
                    "name the first finger's tip keypoint in MouseConfig::tip_keypoint",
                )
            })?;
        let tip_radius_m =
            tip_radius(model, keypoint.link, &keypoint.point_in_link).ok_or_else(|| {
                missing(
                    "tip shape at keypoint",
                    &config.tip_keypoint,
                    "give the tip link a hemisphere (or capped cylinder) centred on the keypoint",
                )
            })?;
        let param = |name: &str| {
            model
                .layout()
                .index_of(name)
                .ok_or_else(|| missing("joint", name, "name the button joints in MouseConfig"))
        };
        Ok(Self {
            tip_link: keypoint.link,
            tip_in_link: keypoint.point_in_link,
            tip_radius_m,
            thumb: param(&config.thumb_joint)?,
            fourth: param(&config.fourth_joint)?,
            table_from_world: model.world_from_base().inverse(),
            config,
        })
    }

    /// The tip radius used for the height (m).
    pub fn tip_radius_m(&self) -> f64 {
        self.tip_radius_m
    }

    /// The mouse state at raw state `q` of `model` (the model this mapping was built for).
    pub fn map(&self, model: &Model, q: &[f64]) -> Result<MouseState, StateError> {
        let poses = model.forward(q)?;
        let tip = self.table_from_world * poses.point_in_world(self.tip_link, &self.tip_in_link);
        let (thumb, fourth) = (q[self.thumb], q[self.fourth]);
        let threshold = self.config.button_threshold_rad;
        Ok(MouseState {
            base_m: [q[0], q[1]],
            height_m: tip.z - self.tip_radius_m,
            thumb_rad: thumb,
            fourth_rad: fourth,
            thumb_pressed: (thumb - self.config.thumb_rest_rad).abs() > threshold,
            fourth_pressed: (fourth - self.config.fourth_rest_rad).abs() > threshold,
        })
    }
}

/// Radius of the round tip shape on `link` whose centre is nearest to `point` (within 1 mm).
fn tip_radius(model: &Model, link: LinkId, point: &Point3<f64>) -> Option<f64> {
    model
        .link(link)
        .visuals
        .iter()
        .filter_map(|s| {
            let (radius, centre_z) = match s.kind {
                ShapeKind::Hemisphere { radius } | ShapeKind::Sphere { radius } => (radius, 0.0),
                ShapeKind::CappedCylinder { radius, length } => (radius, length / 2.0),
                _ => return None,
            };
            let centre = s.link_from_shape * Point3::new(0.0, 0.0, centre_z);
            Some(((centre - point).norm(), radius))
        })
        .filter(|(d, _)| *d < 1e-3)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots/mouse_hand.dh.toml");
        kinematics::load_model(path).expect("mouse_hand")
    }

    #[test]
    fn flat_hand_tip_rests_on_the_table_and_lifting_raises_it() {
        let m = model();
        let mapping = MouseMapping::new(&m, MouseConfig::default()).expect("mapping");
        assert!((mapping.tip_radius_m() - 0.009).abs() < 1e-12);
        let mut q = m.layout().neutral();
        q[0] = 0.1;
        q[1] = -0.05;
        let flat = mapping.map(&m, &q).expect("state");
        assert_eq!(flat.base_m, [0.1, -0.05]);
        // The MCP axis is 10 mm above the table and the finger lies flat: the tip's lowest
        // point is 10 - 9 = 1 mm above the table.
        assert!((flat.height_m - 0.001).abs() < 1e-9, "{}", flat.height_m);
        assert!(!flat.thumb_pressed && !flat.fourth_pressed);
        let mcp = m.layout().index_of("index_mcp").expect("mcp");
        q[mcp] = 30f64.to_radians();
        let lifted = mapping.map(&m, &q).expect("state");
        let reach = 0.045 + 0.025 + 0.024;
        assert!(
            (lifted.height_m - (0.001 + reach * 0.5)).abs() < 1e-9,
            "{}",
            lifted.height_m
        );
        let thumb = m.layout().index_of("thumb_abd").expect("thumb");
        q[thumb] = 20f64.to_radians();
        assert!(mapping.map(&m, &q).expect("state").thumb_pressed);
    }
}
