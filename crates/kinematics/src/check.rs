//! Finite-difference verification of every analytic Jacobian of a model.
//!
//! Used by `artrack kin check` and by the property tests: at random in-limit states it compares
//! point Jacobians (link origins, keypoints, shape centres) and frame Jacobians of every link,
//! with respect to the raw state and the tangent space, against central finite differences of
//! forward kinematics, and reports the worst entry.

use crate::error::StateError;
use crate::model::{LinkId, Model};
use crate::pose::Pose;
use crate::state::{ParamKind, Wrt};
use nalgebra::{Point3, Vector3};
use seeded::Stream;

/// Range used for base parameters without limits when sampling states (m, rad).
pub const UNBOUNDED_SAMPLE_RANGE: (f64, f64) = (-0.5, 0.5);

impl crate::state::StateLayout {
    /// A random state within the limits: uniform per bounded parameter, uniform in
    /// [-0.5, 0.5] m for unbounded translations, [-pi, pi] for unbounded angles, and a
    /// uniformly random unit quaternion.
    pub fn sample(&self, rng: &mut Stream) -> Vec<f64> {
        let mut q: Vec<f64> = self
            .params()
            .iter()
            .map(|p| {
                let (lo, hi) = match (p.lower.is_finite(), p.upper.is_finite()) {
                    (true, true) => (p.lower, p.upper),
                    _ if p.kind.is_angle() => (-std::f64::consts::PI, std::f64::consts::PI),
                    _ => UNBOUNDED_SAMPLE_RANGE,
                };
                rng.uniform_in(lo, hi)
            })
            .collect();
        if let Some(first) = self
            .params()
            .iter()
            .position(|p| matches!(p.kind, ParamKind::BaseQuaternion(0)))
        {
            let mut wxyz: [f64; 4] = std::array::from_fn(|_| rng.normal());
            crate::state::normalise_quaternion(&mut wxyz);
            q[first..first + 4].copy_from_slice(&wxyz);
        }
        q
    }
}

/// The outcome of a check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// States sampled.
    pub samples: usize,
    /// Jacobian entries compared.
    pub entries: usize,
    /// Largest absolute difference between analytic and finite-difference entries.
    pub worst_error: f64,
    /// Where it occurred (Jacobian, link or point, column).
    pub worst_at: String,
}

/// Finite-difference step.
const STEP: f64 = 1e-6;

/// Angular velocity vector w with `Exp(w h) R_minus ~ R_plus` over a central step of 2h.
fn angular_rate(plus: &Pose, minus: &Pose, h: f64) -> Vector3<f64> {
    // vee(R - R^T) / 2 = sin(angle) axis: exact to O(angle^3) and free of acos's
    // cancellation at tiny angles.
    let m = (plus.rotation * minus.rotation.inverse()).into_inner();
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) / (4.0 * h)
}

struct Probe {
    link: LinkId,
    point_in_link: Point3<f64>,
    label: String,
}

fn probes(model: &Model) -> Vec<Probe> {
    let mut out = Vec::new();
    for (i, link) in model.links().iter().enumerate() {
        out.push(Probe {
            link: LinkId(i),
            point_in_link: Point3::origin(),
            label: format!("origin of {}", link.name),
        });
        for (k, s) in link.visuals.iter().enumerate() {
            out.push(Probe {
                link: LinkId(i),
                point_in_link: Point3::from(s.link_from_shape.translation.vector),
                label: format!("shape {k} of {}", link.name),
            });
        }
    }
    for kp in model.keypoints() {
        out.push(Probe {
            link: kp.link,
            point_in_link: kp.point_in_link,
            label: format!("keypoint {}", kp.name),
        });
    }
    out
}

/// Compares every Jacobian of `model` with central finite differences at `samples` random
/// in-limit states drawn from `seed`.
pub fn check_jacobians(
    model: &Model,
    samples: usize,
    seed: u64,
) -> Result<CheckReport, StateError> {
    let mut rng = Stream::new(seed, "kinematics/check");
    let layout = model.layout();
    let probes = probes(model);
    let mut report = CheckReport {
        samples,
        entries: 0,
        worst_error: 0.0,
        worst_at: "nothing compared".into(),
    };
    let note = |err: f64, at: &dyn Fn() -> String, report: &mut CheckReport| {
        report.entries += 1;
        if err > report.worst_error || !err.is_finite() {
            report.worst_error = if err.is_finite() { err } else { f64::INFINITY };
            report.worst_at = at();
        }
    };
    for _ in 0..samples {
        let q = layout.sample(&mut rng);
        let poses = model.forward(&q)?;
        for wrt in [Wrt::Raw, Wrt::Tangent] {
            let names = layout.column_names(wrt);
            let perturbed: Vec<(Vec<Pose>, Vec<Pose>)> = (0..layout.columns(wrt))
                .map(|c| {
                    let (plus, minus) = perturb(model, &q, wrt, c);
                    Ok((
                        model.forward(&plus)?.all().to_vec(),
                        model.forward(&minus)?.all().to_vec(),
                    ))
                })
                .collect::<Result<_, StateError>>()?;
            for probe in &probes {
                let p = poses.point_in_world(probe.link, &probe.point_in_link);
                let j = model.point_jacobian(&poses, probe.link, &p, wrt);
                for (c, (plus, minus)) in perturbed.iter().enumerate() {
                    let fd = (plus[probe.link.0] * probe.point_in_link
                        - minus[probe.link.0] * probe.point_in_link)
                        / (2.0 * STEP);
                    let err = (j.column(c) - fd).abs().max();
                    note(
                        err,
                        &|| {
                            format!(
                                "{wrt:?} point Jacobian of {}, column {}",
                                probe.label, names[c]
                            )
                        },
                        &mut report,
                    );
                }
            }
            for (i, link) in model.links().iter().enumerate() {
                let j = model.frame_jacobian(&poses, LinkId(i), wrt);
                for (c, (plus, minus)) in perturbed.iter().enumerate() {
                    let lin =
                        (plus[i].translation.vector - minus[i].translation.vector) / (2.0 * STEP);
                    let ang = angular_rate(&plus[i], &minus[i], STEP);
                    let col = j.column(c);
                    let err = (col.fixed_rows::<3>(0) - lin)
                        .abs()
                        .max()
                        .max((col.fixed_rows::<3>(3) - ang).abs().max());
                    note(
                        err,
                        &|| {
                            format!(
                                "{wrt:?} frame Jacobian of {}, column {}",
                                link.name, names[c]
                            )
                        },
                        &mut report,
                    );
                }
            }
        }
    }
    Ok(report)
}

/// The states one finite-difference step either side of `q` along column `c`.
pub fn perturb(model: &Model, q: &[f64], wrt: Wrt, c: usize) -> (Vec<f64>, Vec<f64>) {
    match wrt {
        Wrt::Raw => {
            let mut plus = q.to_vec();
            let mut minus = q.to_vec();
            plus[c] += STEP;
            minus[c] -= STEP;
            (plus, minus)
        }
        Wrt::Tangent => {
            let layout = model.layout();
            let mut delta = vec![0.0; layout.tangent_len()];
            delta[c] = 1.0;
            (
                layout.integrate(q, &delta, STEP),
                layout.integrate(q, &delta, -STEP),
            )
        }
    }
}
