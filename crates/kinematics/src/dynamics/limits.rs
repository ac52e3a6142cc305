//! One time step under joint limits by seed 001's lock-and-merge loop (section 5):
//!
//! 1. at time t, mark the joints at a limit (within [`LIMIT_TOLERANCE`]);
//! 2. solve the dynamics for t + dt (ABA with the locked set);
//! 3. along every chain from the base outwards, take the first marked joint that would stay
//!    at its limit over the step — the solved rate `(v + dt a)` points out of the range (the
//!    paper's "keeps at its limit", made precise as in the reading's [R]); if there is none in
//!    any chain, go to 6;
//! 4. lock those joints (zero rate, no motion subspace: the two links they join move as one
//!    merged link, see [`super::ArticulatedBody::forward_dynamics`]);
//! 5. go to 2;
//! 6. integrate to t + dt.
//!
//! "First along the chain" on a general tree: a candidate joint is locked in a pass only when
//! no other candidate lies between it and the base; distal candidates wait for the re-solve
//! (locking all at once mis-locks distal joints whose motion the proximal lock changes).
//!
//! A joint that was inside its range at t but would cross a limit during the step (the paper
//! does not say) is stopped at the limit with zero rate after the position update: so the
//! state never leaves the limits, and the joint is marked at the next step.

use super::{Accelerations, ArticulatedBody, DynState, DynamicsError, Loads};

/// A joint within this distance (rad or m) of a limit counts as at the limit.
pub const LIMIT_TOLERANCE: f64 = 1e-4;

/// What a step did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// ABA solves (passes of steps 2-5).
    pub passes: usize,
    /// Model joints locked at the end of the step.
    pub locked: Vec<usize>,
    /// Joints stopped at a limit they crossed during the step.
    pub clamped: Vec<usize>,
}

/// Which side of its range a joint is at.
#[derive(Clone, Copy, Debug, PartialEq)]
enum AtLimit {
    Lower,
    Upper,
}

impl ArticulatedBody {
    /// One step of `dt` with joint limits by lock-and-merge (module docs of `limits`).
    pub fn step(
        &self,
        state: &mut DynState,
        loads: &Loads,
        dt: f64,
    ) -> Result<StepReport, DynamicsError> {
        let marked: Vec<Option<AtLimit>> = self
            .joints
            .iter()
            .map(|j| at_limit(j.limits, j.raw_index.map(|r| state.q[r])))
            .collect();
        let mut locked = vec![false; self.joints.len()];
        let mut work = self.work();
        let mut report = StepReport::default();
        let acc = loop {
            let acc = self.aba(state, loads, &locked, &mut work)?;
            report.passes += 1;
            let pushing = self.pushing_out(state, &acc, &marked, &locked, dt);
            let to_lock = self.first_along_chains(&pushing);
            if to_lock.is_empty() {
                break acc;
            }
            for k in to_lock {
                locked[k] = true;
            }
        };
        self.apply(state, &acc, &locked, dt);
        report.clamped = self.clamp_crossings(state);
        report.locked = (0..locked.len()).filter(|&k| locked[k]).collect();
        Ok(report)
    }

    /// Per joint: marked, not yet locked, and its solved rate points out of its range.
    fn pushing_out(
        &self,
        state: &DynState,
        acc: &Accelerations,
        marked: &[Option<AtLimit>],
        locked: &[bool],
        dt: f64,
    ) -> Vec<bool> {
        let base = self.base_dofs();
        self.joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                let (Some(side), Some(i), false) = (marked[k], j.velocity_index, locked[k]) else {
                    return false;
                };
                let rate = state.v[i] + dt * acc.joints[i - base];
                match side {
                    AtLimit::Lower => rate < 0.0,
                    AtLimit::Upper => rate > 0.0,
                }
            })
            .collect()
    }

    /// The joints of `candidates` with no other candidate between them and the base.
    fn first_along_chains(&self, candidates: &[bool]) -> Vec<usize> {
        (0..candidates.len())
            .filter(|&k| candidates[k])
            .filter(|&k| {
                let mut link = self.joints[k].parent;
                while let Some(pj) = self.model.links()[link].parent_joint {
                    if candidates[pj.0] {
                        return false;
                    }
                    link = self.joints[pj.0].parent;
                }
                true
            })
            .collect()
    }

    /// Stops every joint that left its range at the limit with zero rate.
    fn clamp_crossings(&self, state: &mut DynState) -> Vec<usize> {
        let mut clamped = Vec::new();
        for (k, j) in self.joints.iter().enumerate() {
            let (Some((lower, upper)), Some(r), Some(i)) =
                (j.limits, j.raw_index, j.velocity_index)
            else {
                continue;
            };
            if state.q[r] < lower || state.q[r] > upper {
                state.q[r] = state.q[r].clamp(lower, upper);
                state.v[i] = 0.0;
                clamped.push(k);
            }
        }
        clamped
    }
}

fn at_limit(limits: Option<(f64, f64)>, value: Option<f64>) -> Option<AtLimit> {
    let ((lower, upper), q) = (limits?, value?);
    if q <= lower + LIMIT_TOLERANCE {
        Some(AtLimit::Lower)
    } else if q >= upper - LIMIT_TOLERANCE {
        Some(AtLimit::Upper)
    } else {
        None
    }
}
