//! The generalized shading-flow constraint (seed 001, sec. 4) for a Lambertian surface under
//! one directional light.
//!
//! Constraint at a model surface point: `C(q, t) = I(pi(X(q)), t) - L(n(q))`. Baumgarte
//! (eq. 5): `C' + alpha C = 0`; expanded (eq. 6 [R], eq. 9):
//! `grad I . (J_p J q') + I_t - L_q q' + alpha (I - L) = 0`. `L_t = 0`: the light is fixed
//! and normals depend on q only.
//!
//! Discretised over one frame (dt = 1 frame) as the reading's [C] "warped" form, so that
//! motions of more than a pixel stay exact: `C_{k+1}(q) = (1 - alpha) C_k(q_k)`, i.e. the
//! residual of a sample is
//!
//! `r(q) = [I_{k+1}(pi(X(q))) - L(n(q))] - (1 - alpha) [I_k(pi(X(q_k))) - L(n(q_k))]`.
//!
//! Its two limiting cases (the paper's, tested on rendered images): with ambient light only
//! `L` is constant and `C_k = 0`, so `r = I_{k+1}(x(q)) - I_k(x(q_k))`, brightness constancy;
//! without motion (`I_{k+1} = I_k`, `q = q_k`) `r = alpha C_k`, the static shading constraint.
//!
//! Lambertian [R] with the renderer's ambient term: `L(n) = c + max(0, b . n)` with
//! `b = rho E l` (albedo times irradiance times the unit direction towards the light) and
//! `c = rho a`. `L_q q' = (n x b) . w_k` where lit (`w_k` the link's angular velocity).
//!
//! Forces [R] (the paper only says "integrated"): minimising `1/2 sum r^2` gives the point
//! force `-r J_p^T grad I^T` (normal flow) and the torque `r (n x b)` on the sample's link.
//! Difference from the reading: both are scaled Gauss-Newton style, `-r grad I / |grad I|^2`
//! (pixels) and `r (n x b) / |n x b|^2` (radians), so that they are displacements on the same
//! scale as the edge and flow cues ([`crate::projection`]); a small regulariser keeps flat
//! patches (`grad I ~ 0`, the palm's faces) from asking for huge displacements: they get the
//! torque only, as the reading says.
//!
//! Where the light comes from: neither the observation nor the camera carries the scene's
//! light, so [`Lambertian::fit`] estimates `c` and `b` from the first frame at the known
//! initial pose (the protocol hands the tracker that pose; the paper fits its model to the
//! first images the same way, sec. 2), by least squares on the model's own normals at its
//! visible interior samples, refit on the lit ones with outliers (cast shadows) removed. No
//! truth buffer is read. With `shading.cast_shadows` on, the fit is repeated once with each
//! normal scaled by the share of the first fit's light that reaches the sample past the
//! model's own shadow map (`c + v max(0, b . n) = c + max(0, b . (v n))`). The reading fits
//! `rho` and `a` per link; one fit for the whole hand is enough here, because the scenes give
//! every link the same skin.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// Regulariser of `|grad I|^2` ((linear intensity per px)^2).
pub const GRADIENT_FLOOR_SQ: f64 = 0.01 * 0.01;
/// Regulariser of `|n x b|^2`.
pub const TORQUE_FLOOR_SQ: f64 = 0.05 * 0.05;

/// `L(n) = c + max(0, b . n)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lambertian {
    /// Ambient term `c = rho a`.
    pub ambient: f64,
    /// `b = rho E l` (world frame, towards the light).
    pub light: Vector3<f64>,
}

impl Lambertian {
    /// Predicted intensity of a surface with world normal `n`.
    pub fn intensity(&self, n: &Vector3<f64>) -> f64 {
        self.ambient + self.light.dot(n).max(0.0)
    }

    /// The same light with its directional term scaled by `visibility` (the share of it that
    /// reaches a point past cast shadows, 0..=1): `c + v max(0, b . n)`.
    pub fn dimmed(&self, visibility: f64) -> Self {
        Self {
            ambient: self.ambient,
            light: self.light * visibility,
        }
    }

    /// Cosine between `n` and the light direction (0 without a directional term).
    pub fn cosine(&self, n: &Vector3<f64>) -> f64 {
        let b = self.light.norm();
        if b > 0.0 { self.light.dot(n) / b } else { 0.0 }
    }

    /// Least-squares fit of `(c, b)` to `(normal, intensity)` pairs (module docs): a linear
    /// fit on all, then three refits on the samples lit by the previous fit (`b . n > 0.1
    /// |b|`, and the unlit ones for `c`) with residuals under 3 median absolute deviations.
    /// `None` when fewer than 8 samples remain or the fit is singular.
    pub fn fit(samples: &[(Vector3<f64>, f64)]) -> Option<Self> {
        let mut fit = linear_fit(samples.iter().map(|(n, i)| (n, *i, true)))?;
        for _ in 0..3 {
            let residuals: Vec<f64> = samples
                .iter()
                .map(|(n, i)| (i - fit.intensity(n)).abs())
                .collect();
            let mad = median(&residuals).max(1e-3);
            let b = fit.light.norm();
            let kept = samples
                .iter()
                .zip(&residuals)
                .filter(|(_, r)| **r < 3.0 * mad);
            let next = linear_fit(kept.map(|((n, i), _)| (n, *i, fit.light.dot(n) > 0.1 * b)));
            match next {
                Some(f) => fit = f,
                None => break,
            }
        }
        Some(fit)
    }

    /// The residual `r` of a sample now seen with intensity `observed` and normal `n`,
    /// whose previous constraint value was `previous_c`, under Baumgarte `alpha`.
    pub fn residual(&self, observed: f64, n: &Vector3<f64>, previous_c: f64, alpha: f64) -> f64 {
        observed - self.intensity(n) - (1.0 - alpha) * previous_c
    }

    /// The rotation (rad, world) that reduces `r` on a surface with normal `n`:
    /// `r (n x b) / (|n x b|^2 + floor)`; zero where unlit.
    pub fn rotation_step(&self, n: &Vector3<f64>, r: f64) -> Vector3<f64> {
        if self.light.dot(n) <= 0.0 {
            return Vector3::zeros();
        }
        let axis = n.cross(&self.light);
        axis * (r / (axis.norm_squared() + TORQUE_FLOOR_SQ))
    }
}

/// Whether lit samples `(n, b)` (world normal, the light that reaches the sample) constrain a
/// rotation about more than one axis. A sample's intensity changes to first order only with
/// rotation about `a = n x b`, so a flat face (one normal) constrains one axis, and the
/// minimum-norm step of [`Lambertian::rotation_step`] turns the link about that axis
/// whatever the true rotation was. True when the second eigenvalue of `sum a a^T` over the
/// lit samples is at least `min_rank` times the first (and the first is positive).
pub fn constrains_several_axes(
    samples: impl IntoIterator<Item = (Vector3<f64>, Vector3<f64>)>,
    min_rank: f64,
) -> bool {
    let mut scatter = Matrix3::zeros();
    for (n, b) in samples {
        if b.dot(&n) > 0.0 {
            let a = n.cross(&b);
            scatter += a * a.transpose();
        }
    }
    let mut e: [f64; 3] = scatter.symmetric_eigenvalues().into();
    e.sort_by(|x, y| y.total_cmp(x));
    e[0] > 0.0 && e[1] >= min_rank * e[0]
}

/// The image displacement (px) that reduces `r` given the image gradient:
/// `-r grad I / (|grad I|^2 + floor)`.
pub fn normal_flow_step(gradient: [f64; 2], r: f64) -> [f64; 2] {
    let g2 = gradient[0] * gradient[0] + gradient[1] * gradient[1] + GRADIENT_FLOOR_SQ;
    [-r * gradient[0] / g2, -r * gradient[1] / g2]
}

/// Least squares of `i = c + b . n` (lit samples) and `i = c` (unlit).
fn linear_fit<'a>(
    samples: impl Iterator<Item = (&'a Vector3<f64>, f64, bool)>,
) -> Option<Lambertian> {
    let mut ata = Matrix4::zeros();
    let mut atb = Vector4::zeros();
    let mut count = 0;
    for (n, i, lit) in samples {
        let row = if lit {
            Vector4::new(1.0, n.x, n.y, n.z)
        } else {
            Vector4::new(1.0, 0.0, 0.0, 0.0)
        };
        ata += row * row.transpose();
        atb += row * i;
        count += 1;
    }
    if count < 8 {
        return None;
    }
    // a tiny ridge keeps a light direction that no sample constrains at zero
    let x = (ata + Matrix4::identity() * 1e-9).cholesky()?.solve(&atb);
    x.iter().all(|v| v.is_finite()).then(|| Lambertian {
        ambient: x[0],
        light: Vector3::new(x[1], x[2], x[3]),
    })
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::{Lambertian, constrains_several_axes};
    use nalgebra::Vector3;
    use proptest::prelude::*;

    proptest! {
        /// Samples of `c + v max(0, b . n)` with cast shadows (v = 0 on a quarter of them):
        /// the fit on the normals scaled by v recovers (c, b), as the tracker's refit uses it.
        #[test]
        fn a_fit_on_dimmed_normals_recovers_a_shadowed_light(
            c in 0.02f64..0.2,
            b in proptest::array::uniform3(-0.8f64..0.8),
            directions in proptest::collection::vec(
                (proptest::array::uniform3(-1.0f64..1.0), proptest::bool::weighted(0.25)),
                400,
            ),
        ) {
            let b = Vector3::from(b);
            prop_assume!(b.norm() > 0.2);
            let truth = Lambertian { ambient: c, light: b };
            // normals clear of the fit's grazing band (lit below a cosine of 0.1 counts as
            // unlit there, see `fit`)
            let samples: Vec<(Vector3<f64>, f64)> = directions
                .iter()
                .filter_map(|(d, shadowed)| {
                    let n = Vector3::from(*d).try_normalize(1e-3)?;
                    let v = if *shadowed { 0.0 } else { 1.0 };
                    (!(-0.02..0.15).contains(&truth.cosine(&n)))
                        .then(|| (n * v, truth.dimmed(v).intensity(&n)))
                })
                .collect();
            let fit = Lambertian::fit(&samples);
            prop_assert!(fit.is_some());
            let fit = fit.unwrap_or(truth);
            prop_assert!((fit.ambient - c).abs() < 1e-6, "{fit:?} against {truth:?}");
            prop_assert!((fit.light - b).norm() < 1e-6, "{fit:?} against {truth:?}");
        }
    }

    #[test]
    fn a_flat_face_constrains_one_rotation_axis_and_a_cylinder_two() {
        let b = Vector3::new(0.3, 0.25, -0.2);
        // a lit face: it constrains one axis (rank 0 accepts it, any rank above refuses it)
        let face = vec![(Vector3::new(0.6, 0.8, 0.0), b); 40];
        assert!(constrains_several_axes(face.iter().copied(), 0.0));
        assert!(!constrains_several_axes(face.iter().copied(), 0.05));
        // a cylinder along z, all round (only its lit half counts)
        let cylinder: Vec<_> = (0..40)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 40.0;
                (Vector3::new(t.cos(), t.sin(), 0.0), b)
            })
            .collect();
        assert!(constrains_several_axes(cylinder.iter().copied(), 0.1));
        // the flat face with a second face beside it whose axis n x b is another one
        let mut box_corner = face.clone();
        box_corner.extend(vec![(Vector3::new(1.0, 0.0, 0.0), b); 20]);
        assert!(constrains_several_axes(box_corner, 0.1));
        // the face lit from behind, or not at all, constrains nothing, even at rank 0
        assert!(!constrains_several_axes(
            face.iter().map(|(n, b)| (*n, -b)),
            0.0
        ));
        assert!(!constrains_several_axes(
            cylinder.iter().map(|(n, _)| (*n, Vector3::zeros())),
            0.0
        ));
        assert!(!constrains_several_axes(std::iter::empty(), 0.0));
    }

    #[test]
    fn dimming_scales_the_directional_term_only() {
        let light = Lambertian {
            ambient: 0.1,
            light: Vector3::new(0.0, 0.0, 0.6),
        };
        let n = Vector3::new(0.0, 0.6, 0.8);
        assert_eq!(light.dimmed(1.0), light);
        assert!((light.dimmed(0.0).intensity(&n) - 0.1).abs() < 1e-15);
        assert!((light.dimmed(0.5).intensity(&n) - (0.1 + 0.5 * 0.48)).abs() < 1e-15);
        assert_eq!(light.dimmed(0.0).rotation_step(&n, 0.2), Vector3::zeros());
    }
}
