//! The BOP toolkit's pose errors (`bop_toolkit_lib/pose_error.py`, Hodaň et al., "BOP
//! challenge 2019"), and the BOP19 results CSV they are computed from.
//!
//! Definitions, with model points `p` (the vertices of `models/obj_NNNNNN.ply`, mm), the
//! estimated pose `(R_e, t_e)`, the true pose `(R_g, t_g)` and the object's symmetry set `S`
//! (the identity, the discrete symmetries of `models_info.json`, each combined with the
//! continuous ones discretised as the toolkit's `misc.get_symmetry_transformations` does):
//! - ADD = mean over `p` of `|(R_e p + t_e) - (R_g p + t_g)|` (mm; Hinterstoisser et al.);
//! - MSSD = min over `S` of max over `p` of `|(R_e p + t_e) - (R_g S p + t_g)|` (mm);
//! - MSPD = the same with both points projected by the image's camera (px).
//!
//! VSD (visible surface discrepancy) is not computed: it compares the test depth image with
//! the model rendered as a depth map at both poses, which needs a renderer of arbitrary PLY
//! meshes; artrack's renderer draws the body's own shapes, not a mesh read from a file.

use crate::error::HarnessError;
use nalgebra::{Matrix3, Point2, Point3, Rotation3, Unit, Vector3};
use serde::Deserialize;
use std::path::Path;

/// The header line of a BOP19 results file.
pub const BOP19_HEADER: &str = "scene_id,im_id,obj_id,score,R,t,time";

/// The toolkit's step for discretising continuous symmetries (`max_sym_disc_step`, the
/// fraction of the diameter the farthest vertex travels per step), as its evaluation uses.
pub const MAX_SYM_DISC_STEP: f64 = 0.01;

/// A rigid transform as BOP files write it: a rotation (or any 3x3 matrix an estimator
/// wrote) and a translation in millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMm {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation (mm).
    pub t: Vector3<f64>,
}

impl RigidMm {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        }
    }

    /// From a row-major rotation and a translation (mm), as scene_gt.json and the CSV hold.
    pub fn from_rows(rows: &[f64; 9], t: &[f64; 3]) -> Self {
        Self {
            r: Matrix3::from_row_slice(rows),
            t: Vector3::from(*t),
        }
    }

    /// `self * p`.
    pub fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.r * p.coords + self.t)
    }

    /// `self * other` (first `other`, then `self`).
    pub fn compose(&self, other: &RigidMm) -> RigidMm {
        RigidMm {
            r: self.r * other.r,
            t: self.r * other.t + self.t,
        }
    }
}

/// Average distance of model points (mm).
pub fn add(est: &RigidMm, gt: &RigidMm, points: &[Point3<f64>]) -> f64 {
    if points.is_empty() {
        return 0.0;
    }
    let sum: f64 = points
        .iter()
        .map(|p| (est.apply(p) - gt.apply(p)).norm())
        .sum();
    sum / points.len() as f64
}

/// Maximum symmetry-aware surface distance (mm); `symmetries` must hold the identity.
pub fn mssd(est: &RigidMm, gt: &RigidMm, points: &[Point3<f64>], symmetries: &[RigidMm]) -> f64 {
    min_over_symmetries(est, gt, points, symmetries, |q| q, |a, b| (a - b).norm())
}

/// The smallest over `symmetries` of the largest distance between a model point placed by
/// `est` and by `gt` composed with the symmetry, each placed point mapped by `map` (the
/// identity for MSSD, the projection for MSPD).
fn min_over_symmetries<P: Copy>(
    est: &RigidMm,
    gt: &RigidMm,
    points: &[Point3<f64>],
    symmetries: &[RigidMm],
    map: impl Fn(Point3<f64>) -> P,
    distance: impl Fn(P, P) -> f64,
) -> f64 {
    let moved: Vec<P> = points.iter().map(|p| map(est.apply(p))).collect();
    symmetries
        .iter()
        .map(|s| {
            let g = gt.compose(s);
            moved
                .iter()
                .zip(points)
                .map(|(&e, p)| distance(e, map(g.apply(p))))
                .fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Maximum symmetry-aware projection distance (px): points in the camera frame (mm) are
/// projected by `project` (which takes metres, as artrack's cameras do).
pub fn mspd(
    est: &RigidMm,
    gt: &RigidMm,
    points: &[Point3<f64>],
    symmetries: &[RigidMm],
    project: impl Fn(&Point3<f64>) -> Point2<f64>,
) -> f64 {
    let px = |q: Point3<f64>| project(&Point3::from(q.coords / 1000.0));
    min_over_symmetries(est, gt, points, symmetries, px, |a: Point2<f64>, b| {
        (a - b).norm()
    })
}

/// One object of `models/models_info.json`: what the errors need.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
pub struct ModelInfo {
    /// Largest distance between two model points (mm).
    pub diameter: f64,
    /// Discrete symmetries, 4x4 row-major (translation in mm).
    #[serde(default)]
    pub symmetries_discrete: Vec<Vec<f64>>,
    /// Continuous rotational symmetries.
    #[serde(default)]
    pub symmetries_continuous: Vec<ContinuousSymmetry>,
}

/// A continuous rotational symmetry: an axis through `offset` (mm).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ContinuousSymmetry {
    /// Direction of the axis.
    pub axis: [f64; 3],
    /// A point on the axis (mm).
    pub offset: [f64; 3],
}

/// The symmetry set of an object, as the toolkit builds it: the identity and the discrete
/// symmetries, each composed with every discretised rotation about every continuous axis
/// (`ceil(pi / max_sym_disc_step)` rotations per axis, angle 0 included).
pub fn symmetry_transformations(
    info: &ModelInfo,
    max_sym_disc_step: f64,
) -> Result<Vec<RigidMm>, String> {
    let mut discrete = vec![RigidMm::identity()];
    for (i, m) in info.symmetries_discrete.iter().enumerate() {
        let m: &[f64; 16] = m.as_slice().try_into().map_err(|_| {
            format!(
                "symmetries_discrete[{i}] has {} numbers, not 16 (a 4x4 matrix)",
                m.len()
            )
        })?;
        discrete.push(RigidMm {
            r: Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]),
            t: Vector3::new(m[3], m[7], m[11]),
        });
    }
    let steps = (std::f64::consts::PI / max_sym_disc_step).ceil() as usize;
    let mut continuous = Vec::new();
    for (i, c) in info.symmetries_continuous.iter().enumerate() {
        let axis = Unit::try_new(Vector3::from(c.axis), 1e-12)
            .ok_or_else(|| format!("symmetries_continuous[{i}] has a zero axis"))?;
        let offset = Vector3::from(c.offset);
        for k in 0..steps {
            let angle = k as f64 * std::f64::consts::TAU / steps as f64;
            let r = *Rotation3::from_axis_angle(&axis, angle).matrix();
            continuous.push(RigidMm {
                r,
                t: offset - r * offset,
            });
        }
    }
    if continuous.is_empty() {
        return Ok(discrete);
    }
    Ok(discrete
        .iter()
        .flat_map(|d| continuous.iter().map(move |c| c.compose(d)))
        .collect())
}

/// One row of a BOP19 results file.
#[derive(Clone, Debug, PartialEq)]
pub struct BopEstimate {
    /// Scene (artrack: camera folder number).
    pub scene_id: usize,
    /// Image (artrack: frame).
    pub im_id: usize,
    /// Object.
    pub obj_id: u32,
    /// Confidence (the highest-scoring estimate of an object in an image is evaluated).
    pub score: f64,
    /// Model-to-camera pose (mm).
    pub pose: RigidMm,
    /// Time the method took on the image (s; -1 when unknown, as BOP allows).
    pub time_s: f64,
}

/// Parses a BOP19 results file (`scene_id,im_id,obj_id,score,R,t,time`: R nine numbers
/// row-major separated by spaces, t three numbers in mm); `path` names it in errors.
pub fn parse_bop19_csv(text: &str, path: &Path) -> Result<Vec<BopEstimate>, HarnessError> {
    let bad = |line: usize, message: String| HarnessError::Estimates {
        path: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    match lines.next() {
        Some((_, header)) if header.replace(' ', "") == BOP19_HEADER => {}
        other => {
            return Err(bad(
                1,
                format!(
                    "the header is `{}`; a BOP19 results file starts with `{BOP19_HEADER}`",
                    other.map_or("", |(_, l)| l)
                ),
            ));
        }
    }
    lines
        .filter(|(_, l)| !l.is_empty())
        .map(|(n, l)| parse_row(l).map_err(|m| bad(n, m)))
        .collect()
}

/// One data row.
fn parse_row(line: &str) -> Result<BopEstimate, String> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    let [scene, im, obj, score, r, t, time] = fields.as_slice() else {
        return Err(format!(
            "{} fields; a row has 7 ({BOP19_HEADER})",
            fields.len()
        ));
    };
    let int = |name: &str, v: &str| {
        v.parse::<usize>()
            .map_err(|_| format!("{name} `{v}` is not a non-negative integer"))
    };
    let number = |name: &str, v: &str| {
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{name} `{v}` is not a finite number"))
    };
    let r: [f64; 9] = numbers(r, "R")?;
    let t: [f64; 3] = numbers(t, "t")?;
    Ok(BopEstimate {
        scene_id: int("scene_id", scene)?,
        im_id: int("im_id", im)?,
        obj_id: u32::try_from(int("obj_id", obj)?)
            .map_err(|_| format!("obj_id `{obj}` is too large"))?,
        score: number("score", score)?,
        pose: RigidMm::from_rows(&r, &t),
        time_s: number("time", time)?,
    })
}

/// `N` finite numbers separated by spaces.
fn numbers<const N: usize>(field: &str, name: &str) -> Result<[f64; N], String> {
    let values: Vec<f64> = field
        .split_whitespace()
        .map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("{name} `{field}` holds something that is not a finite number"))?;
    values.try_into().map_err(|v: Vec<f64>| {
        format!(
            "{name} has {} numbers, not {N} (separate them by spaces)",
            v.len()
        )
    })
}

/// The vertices of an ASCII PLY file (what `artrack generate` writes in models/): the first
/// three properties of each vertex line are x, y, z.
pub fn read_ply_vertices(text: &str, path: &Path) -> Result<Vec<Point3<f64>>, HarnessError> {
    let bad = |message: String| HarnessError::DatasetFile {
        path: path.to_path_buf(),
        message,
    };
    let mut lines = text.lines();
    let mut vertices = None;
    let mut ascii = false;
    for line in lines.by_ref() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", "ascii", ..] => ascii = true,
            ["element", "vertex", n] => {
                vertices = Some(
                    n.parse::<usize>()
                        .map_err(|_| bad(format!("vertex count `{n}` is not a number")))?,
                );
            }
            ["end_header"] => break,
            _ => {}
        }
    }
    if !ascii {
        return Err(bad(
            "not an ASCII PLY (binary models are not read; save it as ASCII, e.g. with meshlab)"
                .into(),
        ));
    }
    let n = vertices.ok_or_else(|| bad("the header has no `element vertex N`".into()))?;
    let mut points = Vec::with_capacity(n);
    for (i, line) in lines.take(n).enumerate() {
        let xyz: Vec<f64> = line
            .split_whitespace()
            .take(3)
            .filter_map(|v| v.parse().ok())
            .collect();
        let [x, y, z] = xyz.as_slice() else {
            return Err(bad(format!("vertex {i} is not three numbers: `{line}`")));
        };
        points.push(Point3::new(*x, *y, *z));
    }
    if points.len() != n {
        return Err(bad(format!(
            "the header says {n} vertices, the file holds {}",
            points.len()
        )));
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cube() -> Vec<Point3<f64>> {
        (0..8)
            .map(|i| {
                let s = |b: i32| if i & b == 0 { -10.0 } else { 10.0 };
                Point3::new(s(1), s(2), s(4))
            })
            .collect()
    }

    fn rotation(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
        *Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).matrix()
    }

    #[test]
    fn a_shift_gives_its_length_as_add_and_mssd() {
        let gt = RigidMm {
            r: rotation(Vector3::new(1.0, 2.0, 3.0), 0.7),
            t: Vector3::new(10.0, -20.0, 500.0),
        };
        let est = RigidMm {
            t: gt.t + Vector3::new(3.0, 4.0, 0.0),
            ..gt
        };
        let pts = cube();
        assert!((add(&est, &gt, &pts) - 5.0).abs() < 1e-9);
        let ident = [RigidMm::identity()];
        assert!((mssd(&est, &gt, &pts, &ident) - 5.0).abs() < 1e-9);
    }

    #[test]
    fn a_turn_about_the_centre_moves_the_corners_by_the_chord() {
        // 90 degrees about z: each cube corner (distance 10 sqrt 2 from the axis) moves by
        // the chord 2 r sin(45 deg) = 20 mm
        let gt = RigidMm::identity();
        let est = RigidMm {
            r: rotation(Vector3::z(), std::f64::consts::FRAC_PI_2),
            t: Vector3::zeros(),
        };
        let pts = cube();
        assert!((add(&est, &gt, &pts) - 20.0).abs() < 1e-9);
        assert!((mssd(&est, &gt, &pts, &[RigidMm::identity()]) - 20.0).abs() < 1e-9);
        // with the cube's quarter turn about z as a symmetry, the same estimate is exact
        let info = ModelInfo {
            diameter: 20.0 * 3f64.sqrt(),
            symmetries_discrete: vec![vec![
                0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ]],
            symmetries_continuous: Vec::new(),
        };
        let syms =
            symmetry_transformations(&info, MAX_SYM_DISC_STEP).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(syms.len(), 2);
        assert!(mssd(&est, &gt, &pts, &syms) < 1e-9);
        assert!(
            (add(&est, &gt, &pts) - 20.0).abs() < 1e-9,
            "ADD ignores symmetries"
        );
    }

    #[test]
    fn mspd_of_a_sideways_shift_is_focal_times_shift_over_depth() {
        // every point at depth 1000 mm, shifted 2 mm sideways: f * 2 / 1000 px with f = 500
        let pts = [Point3::new(0.0, 0.0, 0.0), Point3::new(5.0, 5.0, 0.0)];
        let gt = RigidMm {
            r: Matrix3::identity(),
            t: Vector3::new(0.0, 0.0, 1000.0),
        };
        let est = RigidMm {
            t: gt.t + Vector3::new(2.0, 0.0, 0.0),
            ..gt
        };
        let project =
            |p: &Point3<f64>| Point2::new(500.0 * p.x / p.z + 320.0, 500.0 * p.y / p.z + 240.0);
        let e = mspd(&est, &gt, &pts, &[RigidMm::identity()], project);
        assert!((e - 1.0).abs() < 1e-9, "{e}");
    }

    #[test]
    fn continuous_symmetries_are_discretised_as_the_toolkit_does() {
        let info = ModelInfo {
            diameter: 1.0,
            symmetries_discrete: vec![vec![
                1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 40.0, 0.0, 0.0, 0.0, 1.0,
            ]],
            symmetries_continuous: vec![ContinuousSymmetry {
                axis: [0.0, 0.0, 1.0],
                offset: [0.0, 0.0, 20.0],
            }],
        };
        let syms =
            symmetry_transformations(&info, MAX_SYM_DISC_STEP).unwrap_or_else(|e| panic!("{e}"));
        // ceil(pi / 0.01) = 315 rotations, for the identity and the flip
        assert_eq!(syms.len(), 2 * 315);
        assert_eq!(syms[0], RigidMm::identity());
        // every one maps the axis point (0, 0, 20) onto itself
        for s in &syms {
            assert!(
                (s.apply(&Point3::new(0.0, 0.0, 20.0)) - Point3::new(0.0, 0.0, 20.0)).norm() < 1e-9
            );
        }
        let short = ModelInfo {
            symmetries_discrete: vec![vec![1.0; 12]],
            ..info
        };
        assert!(symmetry_transformations(&short, 0.01).is_err_and(|m| m.contains("not 16")));
    }

    #[test]
    fn a_bop19_file_parses_and_mistakes_name_the_line() {
        let path = Path::new("r.csv");
        let text = format!(
            "{BOP19_HEADER}\n0,3,105,0.9,1 0 0 0 1 0 0 0 1,1.5 -2 700,0.02\n\n1,4,1,1,1 0 0 0 1 0 0 0 1,0 0 1,-1\n"
        );
        let rows = parse_bop19_csv(&text, path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(rows.len(), 2);
        assert_eq!(
            (rows[0].scene_id, rows[0].im_id, rows[0].obj_id),
            (0, 3, 105)
        );
        assert_eq!(rows[0].pose.t, Vector3::new(1.5, -2.0, 700.0));
        assert_eq!(rows[1].time_s, -1.0);
        let err = |text: &str| match parse_bop19_csv(text, path) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted {text}"),
        };
        assert!(err("a,b\n").contains("line 1") && err("a,b\n").contains(BOP19_HEADER));
        let short_r = format!("{BOP19_HEADER}\n0,0,1,1,1 0 0,0 0 0,1\n");
        assert!(err(&short_r).contains("line 2: R has 3 numbers, not 9"));
        let nan = format!("{BOP19_HEADER}\n0,0,1,NaN,1 0 0 0 1 0 0 0 1,0 0 0,1\n");
        assert!(err(&nan).contains("score `NaN`"));
        let fields = format!("{BOP19_HEADER}\n0,0,1\n");
        assert!(err(&fields).contains("3 fields"));
    }

    #[test]
    fn ply_vertices_are_read_and_binary_files_refused() {
        let path = Path::new("obj.ply");
        let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n1 2 3\n4 5 6\n";
        let pts = read_ply_vertices(text, path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            pts,
            vec![Point3::new(1.0, 2.0, 3.0), Point3::new(4.0, 5.0, 6.0)]
        );
        let binary = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nend_header\n";
        assert!(read_ply_vertices(binary, path).is_err_and(|e| e.to_string().contains("ASCII")));
        let short = text.replace("4 5 6\n", "");
        assert!(read_ply_vertices(&short, path).is_err_and(|e| e.to_string().contains("holds 1")));
    }

    fn pose_strategy() -> impl Strategy<Value = RigidMm> {
        (
            prop::array::uniform3(-1.0f64..1.0),
            0.0f64..3.0,
            prop::array::uniform3(-100.0f64..100.0),
        )
            .prop_map(|(axis, angle, t)| RigidMm {
                r: rotation(Vector3::from(axis) + Vector3::new(0.0, 0.0, 1e-3), angle),
                t: Vector3::from(t),
            })
    }

    proptest! {
        #[test]
        fn errors_are_zero_at_the_truth_and_do_not_depend_on_the_world_frame(
            est in pose_strategy(), gt in pose_strategy(), world in pose_strategy()
        ) {
            let pts = cube();
            let ident = [RigidMm::identity()];
            prop_assert!(add(&gt, &gt, &pts) < 1e-9);
            prop_assert!(mssd(&gt, &gt, &pts, &ident) < 1e-9);
            // the same rigid motion applied to both poses changes no distance
            let (we, wg) = (world.compose(&est), world.compose(&gt));
            prop_assert!((add(&we, &wg, &pts) - add(&est, &gt, &pts)).abs() < 1e-6);
            prop_assert!((mssd(&we, &wg, &pts, &ident) - mssd(&est, &gt, &pts, &ident)).abs() < 1e-6);
            // ADD is symmetric in its poses and never above the largest point distance
            prop_assert!((add(&est, &gt, &pts) - add(&gt, &est, &pts)).abs() < 1e-9);
            prop_assert!(add(&est, &gt, &pts) <= mssd(&est, &gt, &pts, &ident) + 1e-9);
        }

        #[test]
        fn an_estimate_at_a_symmetric_pose_has_no_mssd(k in 0usize..315, gt in pose_strategy()) {
            let info = ModelInfo {
                diameter: 1.0,
                symmetries_discrete: Vec::new(),
                symmetries_continuous: vec![ContinuousSymmetry { axis: [0.0, 0.0, 1.0], offset: [0.0, 0.0, 0.0] }],
            };
            let syms = symmetry_transformations(&info, MAX_SYM_DISC_STEP).unwrap_or_else(|e| panic!("{e}"));
            let est = gt.compose(&syms[k]);
            prop_assert!(mssd(&est, &gt, &cube(), &syms) < 1e-9);
        }
    }
}
