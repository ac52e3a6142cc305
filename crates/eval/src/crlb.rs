//! The Cramér-Rao floor (MATH.md, "Cramér-Rao floor"): the smallest palm-position error any
//! unbiased single-frame estimator can reach from the observation model at the true state.
//!
//! The observation model has one 2-row block per keypoint that a camera sees (its projection
//! `(u, v)` with the detector's pixel noise, isotropic `sigma_px`) and, for cameras whose depth
//! noise is modelled, one row per such keypoint for its depth reading (the keypoint's z-depth
//! with the axial noise `sigma_z(z)`; readings outside the sensor's range are left out). The
//! reading's noise is the axial model combined with disparity quantisation (see
//! [`DepthNoise`](crate::truth::DepthNoise)); it is modelled at the keypoint itself: keypoints inside a link read the surface in
//! front of them, a constant offset that does not change the information. Noise is
//! independent across rows, so the Fisher information over the tangent state at the true
//! state is `I = sum_rows J_row^T J_row / sigma_row^2`, with `J = d(u, v) / d(X, Y, Z) *
//! R_camera_from_world * J_point` from the kinematic point Jacobian (`Wrt::Tangent`).
//!
//! For the palm position `g` with `G = d g / d theta` (the palm origin's point Jacobian),
//! `Cov(g) >= G I^-1 G^T` and the floor as an RMSE is `sqrt(trace(G I^-1 G^T))`.
//!
//! Rank deficiency is handled honestly: `I` is decomposed into eigenpairs, eigenvalues below
//! `1e-10` of the largest are its null space. If some row of `G` has a component in that null
//! space the palm is not observable from this frame's observations (too few keypoints seen)
//! and the floor is `None`; otherwise `G I^+ G^T` is the bound (the pseudo-inverse restricted
//! to the observable subspace, which is exact for an estimable function).
//!
//! A noiseless sensor (pixel sigma 0, "perfect" depth) has no finite information and is not
//! modelled here; the harness leaves it out and the report names the model used
//! ([`ObservationNoise::describe`](crate::truth::ObservationNoise::describe)). A tracker that
//! uses priors over time (motion models) can beat a single-frame floor: a ratio below 1 means
//! that, not a bug.

use crate::truth::SequenceTruth;
use kinematics::{Poses, Wrt};
use nalgebra::{DMatrix, DVector, RowDVector, SymmetricEigen};
use seeded::Stream;

/// Eigenvalues below this share of the largest one span the unobservable subspace.
pub const RELATIVE_RANK_TOLERANCE: f64 = 1e-10;
/// A derived quantity is unobservable when more than this share of its Jacobian's squared
/// norm lies in the unobservable subspace.
pub const UNOBSERVABLE_SHARE: f64 = 1e-12;

/// The Fisher information of one frame's observations over the tangent state.
#[derive(Clone, Debug)]
pub struct FisherInformation {
    eigenvalues: DVector<f64>,
    eigenvectors: DMatrix<f64>,
    threshold: f64,
}

impl FisherInformation {
    /// The information in frame `frame` of `truth` (`None` when no observation row has a
    /// finite, positive noise model, or the frame does not exist).
    pub fn at_frame(truth: &SequenceTruth, frame: usize, poses: &mut Poses) -> Option<Self> {
        let model = &truth.model;
        let truth_frame = truth.frames.get(frame)?;
        model.forward_into(&truth_frame.state, poses).ok()?;
        let n = model.layout().tangent_len();
        let pixel_weight = truth
            .noise
            .keypoint_sigma_px
            .filter(|s| s.is_finite() && *s > 0.0)
            .map(|s| 1.0 / (s * s));
        let mut information = DMatrix::<f64>::zeros(n, n);
        let mut rows = 0usize;
        let mut jacobian = kinematics::PointJacobian::zeros(n);
        for (c, camera) in truth.cameras.iter().enumerate() {
            let depth = truth.noise.depth_of(c);
            let camera_from_world = camera.camera_from_world().rotation;
            for (k, keypoint) in model.keypoints().iter().enumerate() {
                if !truth_frame.keypoints_px[c][k].visible {
                    continue;
                }
                let point_world = poses.point_in_world(keypoint.link, &keypoint.point_in_link);
                let point_camera = camera.point_in_camera(&point_world);
                model.point_jacobian_into(
                    poses,
                    keypoint.link,
                    &point_world,
                    Wrt::Tangent,
                    &mut jacobian,
                );
                let in_camera = camera_from_world.matrix() * &jacobian;
                if let Some(w) = pixel_weight {
                    let pixel_rows = camera.projection_jacobian(&point_camera) * &in_camera;
                    for r in 0..2 {
                        add_row(&mut information, &pixel_rows.row(r).into_owned(), w);
                    }
                    rows += 2;
                }
                if let Some(sigma) = depth.sigma_m(point_camera.z) {
                    add_row(
                        &mut information,
                        &in_camera.row(2).into_owned(),
                        1.0 / (sigma * sigma),
                    );
                    rows += 1;
                }
            }
        }
        (rows > 0).then(|| Self::from_matrix(information))
    }

    /// Decomposes a symmetric information matrix.
    pub fn from_matrix(information: DMatrix<f64>) -> Self {
        let eigen = SymmetricEigen::new(information);
        let largest = eigen.eigenvalues.iter().cloned().fold(0.0, f64::max);
        Self {
            threshold: largest * RELATIVE_RANK_TOLERANCE,
            eigenvalues: eigen.eigenvalues,
            eigenvectors: eigen.eigenvectors,
        }
    }

    /// Dimensions the observations constrain.
    pub fn rank(&self) -> usize {
        self.eigenvalues
            .iter()
            .filter(|l| **l > self.threshold)
            .count()
    }

    /// `trace(G I^+ G^T)` for a derived quantity with Jacobian `g` (rows: its components,
    /// columns: the tangent state), `None` when it is not observable.
    pub fn bound_trace(&self, g: &DMatrix<f64>) -> Option<f64> {
        let projected = g * &self.eigenvectors; // column i: G v_i
        let total: f64 = projected.iter().map(|v| v * v).sum();
        let mut unobservable = 0.0;
        let mut trace = 0.0;
        for (i, &lambda) in self.eigenvalues.iter().enumerate() {
            let energy = projected.column(i).norm_squared();
            if lambda > self.threshold {
                trace += energy / lambda;
            } else {
                unobservable += energy;
            }
        }
        (unobservable <= UNOBSERVABLE_SHARE * total.max(f64::MIN_POSITIVE)).then_some(trace)
    }

    /// A draw from `N(0, I^+)` over the tangent state: the error of an efficient estimator
    /// (zero along unobservable directions). The oracle baseline uses it.
    pub fn sample_offset(&self, rng: &mut Stream) -> Vec<f64> {
        let mut offset = DVector::<f64>::zeros(self.eigenvalues.len());
        for (i, &lambda) in self.eigenvalues.iter().enumerate() {
            if lambda > self.threshold {
                offset += self.eigenvectors.column(i) * (rng.normal() / lambda.sqrt());
            }
        }
        offset.iter().copied().collect()
    }
}

fn add_row(information: &mut DMatrix<f64>, row: &RowDVector<f64>, weight: f64) {
    information.ger(weight, &row.transpose(), &row.transpose(), 1.0);
}

/// The palm-position floor (metres) of every frame: `None` where the sequence has no palm, no
/// noise model applies, or the palm is unobservable.
pub fn palm_floor_m(truth: &SequenceTruth) -> Vec<Option<f64>> {
    let Some(palm) = truth.palm_link else {
        return vec![None; truth.frames.len()];
    };
    let mut poses = Poses::for_model(&truth.model);
    (0..truth.frames.len())
        .map(|f| {
            let fisher = FisherInformation::at_frame(truth, f, &mut poses)?;
            let origin = poses.world_from_link(palm).translation.vector.into();
            let g = truth
                .model
                .point_jacobian(&poses, palm, &origin, Wrt::Tangent);
            let g = DMatrix::from_column_slice(3, g.ncols(), g.as_slice());
            fisher.bound_trace(&g).map(f64::sqrt)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_rank_bound_is_the_inverse() {
        // I = diag(4, 1): the floor of coordinate 0 is 1/4, of both 1/4 + 1
        let fisher =
            FisherInformation::from_matrix(DMatrix::from_diagonal(&DVector::from_vec(vec![
                4.0, 1.0,
            ])));
        assert_eq!(fisher.rank(), 2);
        let g0 = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert!((fisher.bound_trace(&g0).unwrap_or(0.0) - 0.25).abs() < 1e-12);
        let both = DMatrix::identity(2, 2);
        assert!((fisher.bound_trace(&both).unwrap_or(0.0) - 1.25).abs() < 1e-12);
    }

    #[test]
    fn unobservable_quantities_have_no_floor() {
        let fisher =
            FisherInformation::from_matrix(DMatrix::from_diagonal(&DVector::from_vec(vec![
                4.0, 0.0,
            ])));
        assert_eq!(fisher.rank(), 1);
        let g1 = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        assert_eq!(fisher.bound_trace(&g1), None);
        let g0 = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert!(fisher.bound_trace(&g0).is_some());
    }

    #[test]
    fn sampled_offsets_have_the_inverse_covariance() {
        let fisher =
            FisherInformation::from_matrix(DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 2.0]));
        let mut rng = Stream::new(7, "crlb-test");
        let n = 20_000;
        let mut cov = DMatrix::<f64>::zeros(2, 2);
        for _ in 0..n {
            let d = DVector::from_vec(fisher.sample_offset(&mut rng));
            cov += &d * d.transpose() / n as f64;
        }
        // inverse of [[4,1],[1,2]] = [[2,-1],[-1,4]] / 7
        let expected = DMatrix::from_row_slice(2, 2, &[2.0, -1.0, -1.0, 4.0]) / 7.0;
        assert!((cov - expected).abs().max() < 0.01);
    }
}
