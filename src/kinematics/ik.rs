//! Inverse kinematics by damped least squares on a numerical Jacobian.
//!
//! Generic over the URDF chain: it only needs forward kinematics. Position and orientation
//! errors are weighted so that 1 rad of orientation error counts like `orientation_weight`
//! metres of position error.

use glam::Vec3;
use rapier3d::glamx::Pose3;

use super::tree::KinematicTree;

/// Tuning of the IK solver.
#[derive(Clone, Copy, Debug)]
pub struct IkOptions {
    pub max_iterations: usize,
    /// Accepted position error, metres.
    pub position_tolerance: f32,
    /// Accepted orientation error, radians.
    pub orientation_tolerance: f32,
    pub damping: f32,
    pub orientation_weight: f32,
    /// Largest change of one joint per iteration (keeps the solution near the seed).
    pub max_step: f32,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            max_iterations: 150,
            position_tolerance: 1e-3,
            orientation_tolerance: 1e-2,
            damping: 0.02,
            orientation_weight: 0.3,
            max_step: 0.25,
        }
    }
}

/// Result of an IK solve: the joint values reached and the remaining error.
#[derive(Clone, Debug)]
pub struct IkSolution {
    pub q: Vec<f32>,
    pub position_error: f32,
    pub orientation_error: f32,
    pub converged: bool,
}

fn pose_error(current: &Pose3, target: &Pose3, weight: f32) -> ([f32; 6], f32, f32) {
    let dp = target.translation - current.translation;
    let dq = target.rotation * current.rotation.inverse();
    let dq = if dq.w < 0.0 { -dq } else { dq };
    let (axis, angle) = dq.to_axis_angle();
    let dr = if angle.is_finite() && axis.is_finite() {
        axis * angle
    } else {
        Vec3::ZERO
    };
    let w = weight;
    (
        [dp.x, dp.y, dp.z, dr.x * w, dr.y * w, dr.z * w],
        dp.length(),
        dr.length(),
    )
}

/// Solves for joint values that put link `tip` at `target`, starting from `seed`.
///
/// Only the joints on the chain from the root to `tip` move; other entries of `seed` are kept.
/// Limits are enforced at every iteration. The result says whether it converged; a
/// non-converged result is the closest configuration found, never a panic.
pub fn solve_pose(
    tree: &KinematicTree,
    base: Pose3,
    tip: usize,
    target: Pose3,
    seed: &[f32],
    options: &IkOptions,
) -> IkSolution {
    let chain = tree.chain_to(tip);
    let mut q: Vec<f32> = seed.to_vec();
    q.resize(tree.dof(), 0.0);
    tree.clamp(&mut q);
    let n = chain.len();
    let mut poses = Vec::with_capacity(tree.links.len());
    let mut jac = vec![[0.0f32; 6]; n];
    let eps = 1e-4f32;
    let mut best = (f32::INFINITY, q.clone(), f32::INFINITY, f32::INFINITY);
    let target = Pose3::from_parts(target.translation, target.rotation.normalize());
    for _ in 0..options.max_iterations {
        tree.forward(base, &q, &mut poses);
        let (err, pe, oe) = pose_error(&poses[tip], &target, options.orientation_weight);
        let score = pe + oe * options.orientation_weight;
        if score < best.0 {
            best = (score, q.clone(), pe, oe);
        }
        if pe <= options.position_tolerance && oe <= options.orientation_tolerance {
            return IkSolution {
                q,
                position_error: pe,
                orientation_error: oe,
                converged: true,
            };
        }
        // Numerical Jacobian of the weighted pose error with respect to the chain's joints.
        for (c, &v) in chain.iter().enumerate() {
            let saved = q[v];
            q[v] = saved + eps;
            tree.forward(base, &q, &mut poses);
            let (e2, _, _) = pose_error(&poses[tip], &target, options.orientation_weight);
            q[v] = saved;
            for r in 0..6 {
                jac[c][r] = (err[r] - e2[r]) / eps; // d(pose)/dq = -d(error)/dq
            }
        }
        // dq = J^T (J J^T + λ² I)^-1 e, solved as a 6x6 system.
        let mut a = [[0.0f32; 6]; 6];
        for (r, row) in a.iter_mut().enumerate() {
            for (c2, cell) in row.iter_mut().enumerate() {
                *cell = (0..n).map(|k| jac[k][r] * jac[k][c2]).sum::<f32>();
            }
            row[r] += options.damping * options.damping;
        }
        let Some(y) = solve6(a, err) else { break };
        for (c, &v) in chain.iter().enumerate() {
            let step: f32 = (0..6).map(|r| jac[c][r] * y[r]).sum();
            q[v] += step.clamp(-options.max_step, options.max_step);
        }
        tree.clamp(&mut q);
    }
    IkSolution {
        q: best.1,
        position_error: best.2,
        orientation_error: best.3,
        converged: false,
    }
}

/// Gaussian elimination with partial pivoting on a 6x6 system; `None` if singular.
#[allow(clippy::needless_range_loop)] // row/column indices are the clearest form here
fn solve6(mut a: [[f32; 6]; 6], mut b: [f32; 6]) -> Option<[f32; 6]> {
    for col in 0..6 {
        let pivot = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..6 {
            let f = a[row][col] / a[col][col];
            for k in col..6 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0f32; 6];
    for row in (0..6).rev() {
        let s: f32 = (row + 1..6).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
