//! Suite files: which scenarios to run, with which trackers, frames, seeds, detector and
//! scoring parameters.
//!
//! A suite is a TOML file (scenarios/default-suite.toml). Only the scenario list is required;
//! every other table is optional and has the defaults shown:
//!
//! ```toml
//! name = "default"            # default: the file name without .toml
//! trackers = ["oracle", "frozen", "digiteyes"]   # default: every registered tracker
//! seeds = 1                   # seeds per scenario: the scenario's seed s, then s+1, ...
//! frames = 60                 # cap on every scenario's frame count (default: the scenario's)
//! overlays = true             # overlay images in the report
//!
//! [detector.keypoints]        # the simulated detector (detector crate; every field optional)
//! pixel_sigma_px = 1.5
//! [detector.joints]
//! half_turn_confusion = 0.3
//!
//! [scoring]
//! loss_threshold_cm = 5.0
//! occlusion_edges = [0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
//! min_iou = 0.5               # multi-target match criterion (or max_centre_px = 20)
//! merge_coverage = 0.8
//! interaction_px = 50.0       # hands nearer than this interact (CPMC hand scores)
//!
//! [runner]
//! divergence_m = 10.0         # an estimate this far from the body is a divergence (failed run)
//!
//! [bodies.kuka_lwr4_sdh2]     # which links the palm and forearm errors are measured at
//! palm_link = "sdh2_palm_link"
//! forearm_link = "lwr_arm_5_link"
//!
//! [[sweep]]                      # scenarios forming one family: the report draws one curve
//! name = "kuka_occlusion_sweep"
//! parameter = "occluder_radius_m"
//! values = [0.0, 0.02]           # strictly increasing, one per member
//! scenarios = ["kuka_occlusion_sweep_0", "kuka_occlusion_sweep_1"]   # scenario names
//!
//! [[variant]]                    # a registered variant with some parameters changed
//! id = "digiteyes_it1"           # its new id
//! of = "digiteyes"               # the registered variant it starts from
//! params = { iterations = 1 }    # validated by the family, like a built-in variant's
//! scenarios = ["mouse_hand_3d_mouse"]   # optional: only these (default: every fitting body)
//!
//! [[sweep]]                      # a tracker sweep: one curve per scenario
//! name = "digiteyes_iterations"
//! parameter = "iterations_per_frame"
//! values = [1, 4]
//! trackers = ["digiteyes_it1", "digiteyes"]   # tracker ids, one per value
//! scenarios = []                 # optional: the scenarios drawn (default: every one run)
//!
//! [[comparison]]                 # a study's paired comparison: a table of its own in the report
//! a = "coarse_to_fine_kpe"       # tracker ids
//! b = "coarse_to_fine"
//! metric = "palm_err_cm"         # optional: a frames CSV column, or "main" (the default)
//! scenarios = ["kuka_grasp_box"] # optional: default every scenario both ran
//! tie = 0.0                      # optional: |A - B| <= tie counts as a tie
//!
//! [[scenario]]
//! path = "kuka_grasp_box.toml"   # relative to this file
//! frames = 90                    # optional, overrides the cap
//! trackers = ["coarse_to_fine_kp"]   # optional, restricts the suite's list
//! name = "kuka_grasp_box_160"    # optional: run under this name (a file listed twice)
//! resolution = [160, 120]        # optional: every camera at this size, pose and FOV kept
//! ```
//!
//! Unknown fields are refused (a typo must not silently change a benchmark).

use crate::error::HarnessError;
use detector::SimulatedDetectorParams;
use eval::{MatchCriterion, MultiTargetConfig, ScoreConfig};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One scenario entry of a suite.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteScenario {
    /// Scenario file, relative to the suite file.
    pub path: PathBuf,
    /// Frame count for this scenario (overrides the suite's cap).
    #[serde(default)]
    pub frames: Option<usize>,
    /// Trackers for this scenario (a subset of the suite's).
    #[serde(default)]
    pub trackers: Option<Vec<String>>,
    /// A note for readers of the suite file (not used).
    #[serde(default)]
    pub description: Option<String>,
    /// Runs the scenario under this name instead of its file's (a file listed twice, say at
    /// two image sizes, needs a name per entry).
    #[serde(default)]
    pub name: Option<String>,
    /// Every camera at `[width, height]` pixels, pose and field of view kept (a resolution
    /// sweep).
    #[serde(default)]
    pub resolution: Option<[u32; 2]>,
}

/// A tracker variant the suite defines: a registered variant with some parameters changed
/// (an iterations or particles sweep, an ablation). Its parameters are validated by the
/// family like those of a built-in variant.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteVariant {
    /// The new variant's id (lower-case letters, digits, `_`; unique among the trackers).
    pub id: String,
    /// The registered variant it starts from.
    pub of: String,
    /// The parameters that differ, as the variant's card writes them (`artrack list --json`);
    /// nested tables for nested parameters.
    #[serde(default)]
    pub params: toml::Table,
    /// Only on these scenarios (names); absent: on every scenario whose body it tracks.
    #[serde(default)]
    pub scenarios: Option<Vec<String>>,
}

/// Scoring parameters as written in the suite.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScoringSection {
    /// Main error beyond which a frame is lost (cm).
    pub loss_threshold_cm: f64,
    /// Occluded-fraction bin edges.
    pub occlusion_edges: Vec<f64>,
    /// Multi-target match: IoU at least this (unless `max_centre_px` is given).
    pub min_iou: f64,
    /// Multi-target match by centre distance instead (pixels).
    pub max_centre_px: Option<f64>,
    /// Share of a true box another target's box must cover for a false merge.
    pub merge_coverage: f64,
    /// Targets nearer than this interact (px; the CPMC papers' hand-distance threshold).
    pub interaction_px: f64,
}

impl Default for ScoringSection {
    fn default() -> Self {
        let d = ScoreConfig::default();
        Self {
            loss_threshold_cm: d.loss_threshold_cm,
            occlusion_edges: d.occlusion_edges,
            min_iou: 0.5,
            max_centre_px: None,
            merge_coverage: d.multi_target.merge_coverage,
            interaction_px: d.multi_target.interaction_px,
        }
    }
}

impl ScoringSection {
    /// The scorer's configuration.
    pub fn score_config(&self) -> ScoreConfig {
        ScoreConfig {
            loss_threshold_cm: self.loss_threshold_cm,
            occlusion_edges: self.occlusion_edges.clone(),
            multi_target: MultiTargetConfig {
                criterion: match self.max_centre_px {
                    Some(max_px) => MatchCriterion::CentreDistancePx { max_px },
                    None => MatchCriterion::Iou {
                        min_iou: self.min_iou,
                    },
                },
                merge_coverage: self.merge_coverage,
                interaction_px: self.interaction_px,
            },
        }
    }
}

/// Runner parameters.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunnerSection {
    /// An estimated palm (for bodies without a palm link: the mean keypoint, or the mean link
    /// origin) farther than this from the truth is a divergence: the run is recorded as failed
    /// (m).
    pub divergence_m: f64,
}

impl Default for RunnerSection {
    fn default() -> Self {
        Self { divergence_m: 10.0 }
    }
}

/// Where position errors are measured on a body.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// The palm / end-effector link.
    pub palm_link: Option<String>,
    /// The forearm link.
    pub forearm_link: Option<String>,
}

/// The links of the robots shipped in robots/ (a suite's `[bodies]` table overrides them).
pub fn default_bodies() -> BTreeMap<String, BodySection> {
    let body = |palm: &str, forearm: Option<&str>| BodySection {
        palm_link: Some(palm.to_string()),
        forearm_link: forearm.map(str::to_string),
    };
    BTreeMap::from([
        // Rauch et al. measure the palm and the forearm; the LWR4's forearm is the link that
        // carries the 0.39 m segment between elbow and wrist.
        (
            "kuka_lwr4_sdh2".to_string(),
            body("sdh2_palm_link", Some("lwr_arm_5_link")),
        ),
        (
            "kuka_lwr4".to_string(),
            body("lwr_arm_7_link", Some("lwr_arm_5_link")),
        ),
        ("hand27".to_string(), body("palm", None)),
        ("hand20".to_string(), body("palm", None)),
        ("mouse_hand".to_string(), body("palm", None)),
    ])
}

/// The suite file as written.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    trackers: Option<Vec<String>>,
    #[serde(default)]
    seeds: Option<u64>,
    #[serde(default)]
    frames: Option<usize>,
    #[serde(default)]
    overlays: Option<bool>,
    #[serde(default)]
    detector: SimulatedDetectorParams,
    #[serde(default)]
    scoring: ScoringSection,
    #[serde(default)]
    runner: RunnerSection,
    #[serde(default)]
    bodies: BTreeMap<String, BodySection>,
    #[serde(default)]
    sweep: Vec<eval::Sweep>,
    #[serde(default)]
    comparison: Vec<eval::ComparisonRequest>,
    #[serde(default)]
    variant: Vec<SuiteVariant>,
    scenario: Vec<SuiteScenario>,
}

/// A validated suite.
#[derive(Clone, Debug, PartialEq)]
pub struct Suite {
    /// Name (results.json's `suite`).
    pub name: String,
    /// The suite file.
    pub path: PathBuf,
    /// Trackers to run (`None`: every registered one).
    pub trackers: Option<Vec<String>>,
    /// Seeds per scenario.
    pub seeds: u64,
    /// Cap on frame counts.
    pub frames: Option<usize>,
    /// Whether to draw overlays.
    pub overlays: bool,
    /// Simulated detector parameters.
    pub detector: SimulatedDetectorParams,
    /// Scoring parameters.
    pub scoring: ScoringSection,
    /// Runner parameters.
    pub runner: RunnerSection,
    /// Palm and forearm links per model name (defaults merged with the file's).
    pub bodies: BTreeMap<String, BodySection>,
    /// Scenario families declared as sweeps (by scenario name; results.json keeps them).
    pub sweeps: Vec<eval::Sweep>,
    /// Paired comparisons a study asks for (`[[comparison]]`; results.json keeps them and the
    /// report gives each a table).
    pub comparisons: Vec<eval::ComparisonRequest>,
    /// Tracker variants the suite defines (`[[variant]]`), registered for its runs.
    pub variants: Vec<SuiteVariant>,
    /// Scenario entries, paths resolved against the suite's folder.
    pub scenarios: Vec<SuiteScenario>,
}

impl Suite {
    /// Reads and validates a suite file.
    pub fn load(path: &Path) -> Result<Suite, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|e| HarnessError::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses suite text as if read from `path` (relative paths resolve against its folder).
    pub fn parse(text: &str, path: &Path) -> Result<Suite, HarnessError> {
        let file: SuiteFile = toml::from_str(text).map_err(|e| HarnessError::SuiteSyntax {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let invalid = |field: &str, value: String, fix: &str| HarnessError::SuiteInvalid {
            path: path.to_path_buf(),
            field: field.to_string(),
            value,
            fix: fix.to_string(),
        };
        if file.scenario.is_empty() {
            return Err(invalid(
                "scenario",
                "[]".into(),
                "list at least one [[scenario]] with a `path`",
            ));
        }
        for (i, entry) in file.scenario.iter().enumerate() {
            let same = |e: &SuiteScenario| e.path == entry.path && e.name == entry.name;
            if let Some(first) = file.scenario[..i].iter().position(same) {
                return Err(invalid(
                    &format!("scenario[{i}].path"),
                    entry.path.display().to_string(),
                    &format!(
                        "scenario[{first}] already lists it; list each scenario once, or give each entry its own `name`"
                    ),
                ));
            }
            if let Some(fix) = entry_problem(entry) {
                return Err(invalid(
                    &format!("scenario[{i}]"),
                    entry.path.display().to_string(),
                    &fix,
                ));
            }
        }
        for (i, v) in file.variant.iter().enumerate() {
            if let Some(first) = file.variant[..i].iter().position(|w| w.id == v.id) {
                return Err(invalid(
                    &format!("variant[{i}].id"),
                    v.id.clone(),
                    &format!("variant[{first}] already defines it; give each variant its own id"),
                ));
            }
        }
        if file.seeds == Some(0) {
            return Err(invalid("seeds", "0".into(), "give at least 1 seed"));
        }
        for (field, frames) in std::iter::once(("frames".to_string(), file.frames)).chain(
            file.scenario
                .iter()
                .enumerate()
                .map(|(i, s)| (format!("scenario[{i}].frames"), s.frames)),
        ) {
            if frames == Some(0) {
                return Err(invalid(&field, "0".into(), "give at least 1 frame"));
            }
        }
        file.detector
            .validate()
            .map_err(|e| invalid("detector", String::new(), &e.to_string()))?;
        file.scoring
            .score_config()
            .validate()
            .map_err(|e| invalid("scoring", String::new(), &e.to_string()))?;
        if !(file.runner.divergence_m.is_finite() && file.runner.divergence_m > 0.0) {
            return Err(invalid(
                "runner.divergence_m",
                file.runner.divergence_m.to_string(),
                "give a positive distance in metres, e.g. 10",
            ));
        }
        for (i, sweep) in file.sweep.iter().enumerate() {
            if let Some(fix) = sweep.problem() {
                return Err(invalid(&format!("sweep[{i}]"), sweep.name.clone(), &fix));
            }
        }
        for (i, c) in file.comparison.iter().enumerate() {
            if let Some(fix) = c.problem() {
                let value = format!("a = {:?}, b = {:?}, tie = {}", c.a, c.b, c.tie);
                return Err(invalid(&format!("comparison[{i}]"), value, &fix));
            }
        }
        let mut bodies = default_bodies();
        bodies.extend(file.bodies);
        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("suite")
                .to_string()
        });
        Ok(Suite {
            name,
            path: path.to_path_buf(),
            trackers: file.trackers,
            seeds: file.seeds.unwrap_or(1),
            frames: file.frames,
            overlays: file.overlays.unwrap_or(true),
            detector: file.detector,
            scoring: file.scoring,
            runner: file.runner,
            bodies,
            sweeps: file.sweep,
            comparisons: file.comparison,
            variants: file.variant,
            scenarios: file
                .scenario
                .into_iter()
                .map(|s| SuiteScenario {
                    path: folder.join(&s.path),
                    ..s
                })
                .collect(),
        })
    }

    /// The suite's variants (`[[variant]]`), each with its parameters as a JSON patch.
    pub fn variant_patches(&self) -> Result<Vec<(&SuiteVariant, serde_json::Value)>, HarnessError> {
        self.variants
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let patch =
                    serde_json::to_value(&v.params).map_err(|e| HarnessError::SuiteInvalid {
                        path: self.path.clone(),
                        field: format!("variant[{i}].params"),
                        value: v.params.to_string(),
                        fix: format!("give parameters as a TOML table ({e})"),
                    })?;
                Ok((v, patch))
            })
            .collect()
    }

    /// The frame count of a scenario entry: its own, else the suite's cap, else `None` (the
    /// scenario's), all under the command line's `--frames` when given.
    pub fn frames_of(&self, entry: &SuiteScenario, command_line: Option<usize>) -> Option<usize> {
        command_line.or(entry.frames).or(self.frames)
    }
}

/// Why a scenario entry's overrides are unusable, as a fix (`None`: fine).
fn entry_problem(entry: &SuiteScenario) -> Option<String> {
    if let Some(name) = &entry.name {
        let ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !ok {
            return Some(format!(
                "name {name:?}: use letters, digits, `_` and `-` (it names files)"
            ));
        }
    }
    match entry.resolution {
        Some([w, h]) if w == 0 || h == 0 || w > 16384 || h > 16384 => Some(format!(
            "resolution [{w}, {h}]: give image sides of 1 to 16384 pixels"
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_minimal_suite_is_a_scenario_list() {
        let s = Suite::parse(
            "[[scenario]]\npath = \"a.toml\"\n",
            Path::new("/x/default-suite.toml"),
        );
        let s = s.unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, "default-suite");
        assert_eq!(s.scenarios[0].path, PathBuf::from("/x/a.toml"));
        assert_eq!(s.seeds, 1);
        assert!(s.overlays);
        assert_eq!(
            s.bodies["kuka_lwr4_sdh2"].palm_link.as_deref(),
            Some("sdh2_palm_link")
        );
    }

    #[test]
    fn the_shipped_suite_and_tolerances_parse() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let suite = Suite::load(&root.join("../../scenarios/default-suite.toml"));
        let suite = suite.unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(suite.name, "default");
        // the occlusion sweep and the scaling sweeps (image size, iterations, particles)
        assert_eq!(suite.sweeps.len(), 4, "{:?}", suite.sweeps);
        assert_eq!(suite.sweeps.iter().filter(|s| s.over_trackers()).count(), 2);
        let registry = crate::Registry::for_suite(&suite).unwrap_or_else(|e| panic!("{e}"));
        for id in suite.sweeps.iter().flat_map(|s| &s.trackers) {
            assert!(registry.get(id).is_some(), "{id}");
        }
        assert!(
            suite.scenarios.iter().all(|s| s.path.is_file()),
            "{:?}",
            suite.scenarios
        );
        let tolerances = eval::Tolerances::load(&root.join("../../results/tolerances.toml"));
        assert!(tolerances.is_ok_and(|t| t.metrics.contains_key("palm_err_cm_mean")));
    }

    #[test]
    fn mistakes_are_refused_with_the_field() {
        let cases = [
            ("[[scenario]]\npath = \"a.toml\"\nfrmes = 3\n", "frmes"),
            ("seeds = 0\n[[scenario]]\npath = \"a.toml\"\n", "seeds"),
            (
                "[[scenario]]\npath = \"a.toml\"\nframes = 0\n",
                "scenario[0].frames",
            ),
            (
                "[detector.keypoints]\npixel_sigma_px = -1\n[[scenario]]\npath = \"a\"\n",
                "keypoints.pixel_sigma_px",
            ),
            (
                "[scoring]\nmin_iou = 2\n[[scenario]]\npath = \"a\"\n",
                "min_iou",
            ),
            (
                "[runner]\ndivergence_m = 0\n[[scenario]]\npath = \"a\"\n",
                "divergence_m",
            ),
            ("scenario = []\n", "scenario"),
            (
                "[[sweep]]\nname = \"s\"\nparameter = \"r_m\"\nvalues = [0.1, 0.1]\nscenarios = [\"a\", \"b\"]\n[[scenario]]\npath = \"a\"\n",
                "sweep[0]",
            ),
            (
                "[[sweep]]\nname = \"s\"\nparameter = \"r_m\"\nvalues = [0.1, 0.2]\nscenarios = [\"a\"]\n[[scenario]]\npath = \"a\"\n",
                "one scenario per value",
            ),
            (
                "[[sweep]]\nname = \"s\"\nparamter = \"r_m\"\n[[scenario]]\npath = \"a\"\n",
                "paramter",
            ),
            (
                "[[sweep]]\nname = \"s\"\nparameter = \"n\"\nvalues = [1, 2]\ntrackers = [\"a\"]\n[[scenario]]\npath = \"a\"\n",
                "one tracker per value",
            ),
            (
                "[[scenario]]\npath = \"a.toml\"\nresolution = [0, 120]\n",
                "scenario[0]",
            ),
            (
                "[[scenario]]\npath = \"a.toml\"\nname = \"a b\"\n",
                "letters, digits",
            ),
            (
                "[[scenario]]\npath = \"a.toml\"\n[[scenario]]\npath = \"a.toml\"\n",
                "its own `name`",
            ),
            (
                "[[variant]]\nid = \"v\"\nof = \"x\"\n[[variant]]\nid = \"v\"\nof = \"y\"\n[[scenario]]\npath = \"a\"\n",
                "variant[1].id",
            ),
            (
                "[[variant]]\nid = \"v\"\nof = \"x\"\nparams = 3\n[[scenario]]\npath = \"a\"\n",
                "params",
            ),
        ];
        for (text, field) in cases {
            let e = Suite::parse(text, Path::new("s.toml"))
                .err()
                .map(|e| e.to_string());
            assert!(
                e.as_deref().is_some_and(|m| m.contains(field)),
                "{text:?}: {e:?}"
            );
        }
    }
}
