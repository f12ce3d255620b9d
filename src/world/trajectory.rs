//! Smooth, speed- and acceleration-limited arm trajectories.
//!
//! A trajectory is a list of segments, each sampled densely in joint space (IK on a straight
//! Cartesian line, or linear joint interpolation) and timed with a minimum-jerk profile
//! s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, which starts and ends at rest. Its peak speed is 1.875·Δ/T and
//! its peak acceleration 5.774·Δ/T², so the duration T of each segment is the shortest that
//! keeps every joint within its speed and acceleration limits and the tool within its speed.

use glam::Vec3;

use crate::kinematics::ArmModel;

const PEAK_SPEED: f32 = 1.875;
const PEAK_ACCEL: f32 = 5.7735;
/// Cartesian sampling step along straight segments, metres.
const SAMPLE_STEP: f32 = 0.005;

/// Limits the time scaling respects.
#[derive(Clone, Copy, Debug)]
pub struct MotionLimits {
    pub joint_speed: f32,
    pub joint_accel: f32,
    pub tool_speed: f32,
}

#[derive(Clone, Debug)]
struct Segment {
    /// Joint samples at evenly spaced path parameters s ∈ [0, 1].
    samples: Vec<Vec<f32>>,
    duration: f32,
}

/// A timed joint-space path.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    segments: Vec<Segment>,
}

/// The IK could not follow a straight line: the target is outside the workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unreachable {
    pub point: Vec3,
}

impl Trajectory {
    pub fn duration(&self) -> f32 {
        self.segments.iter().map(|s| s.duration).sum()
    }

    /// Appends a straight tool line from the end of the trajectory (or `start_q`) to `to`,
    /// pointing down with the gripper turned by `yaw` (interpolated from `from_yaw`).
    pub fn push_line(
        &mut self,
        arm: &ArmModel,
        start_q: &[f32],
        from_yaw: f32,
        to: Vec3,
        yaw: f32,
        limits: &MotionLimits,
    ) -> Result<Vec<f32>, Unreachable> {
        let q0 = self.end_or(start_q);
        let from = arm.tool_pose(&q0).translation;
        let length = from.distance(to);
        let turn = wrap_angle(yaw - from_yaw).abs();
        let n = ((length / SAMPLE_STEP).ceil() as usize)
            .max((turn / 0.05).ceil() as usize)
            .max(1);
        let mut samples = Vec::with_capacity(n + 1);
        samples.push(q0.clone());
        let mut q = q0;
        for i in 1..=n {
            let s = i as f32 / n as f32;
            let point = from.lerp(to, s);
            let y = from_yaw + wrap_angle(yaw - from_yaw) * s;
            let solved = arm
                .solve_top_down_exact(point, y, &q)
                .ok_or(Unreachable { point })?;
            q = solved;
            samples.push(q.clone());
        }
        let end = q.clone();
        self.push_samples(samples, length, arm, limits);
        Ok(end)
    }

    /// Appends a joint-space move from the end of the trajectory (or `start_q`) to `target`.
    pub fn push_joint_move(
        &mut self,
        arm: &ArmModel,
        start_q: &[f32],
        target: &[f32],
        limits: &MotionLimits,
    ) -> Vec<f32> {
        let q0 = self.end_or(start_q);
        let biggest = q0
            .iter()
            .zip(target)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        let n = ((biggest / 0.01).ceil() as usize).max(1);
        let samples: Vec<Vec<f32>> = (0..=n)
            .map(|i| {
                let s = i as f32 / n as f32;
                q0.iter()
                    .zip(target)
                    .map(|(a, b)| a + (b - a) * s)
                    .collect()
            })
            .collect();
        let from = arm.tool_pose(&q0).translation;
        let to = arm.tool_pose(target).translation;
        self.push_samples(samples, from.distance(to), arm, limits);
        target.to_vec()
    }

    fn end_or(&self, start_q: &[f32]) -> Vec<f32> {
        self.segments
            .last()
            .and_then(|s| s.samples.last())
            .cloned()
            .unwrap_or_else(|| start_q.to_vec())
    }

    fn push_samples(
        &mut self,
        samples: Vec<Vec<f32>>,
        tool_length: f32,
        arm: &ArmModel,
        limits: &MotionLimits,
    ) {
        let n = (samples.len() - 1).max(1) as f32;
        // Largest joint rate per unit of path parameter, over the arm's joints.
        let mut rate = 0.0f32;
        for pair in samples.windows(2) {
            for &v in &arm.arm_variables {
                rate = rate.max((pair[1][v] - pair[0][v]).abs() * n);
            }
        }
        let t_speed = PEAK_SPEED * (rate / limits.joint_speed).max(tool_length / limits.tool_speed);
        let t_accel = (PEAK_ACCEL * rate / limits.joint_accel).sqrt();
        let duration = t_speed.max(t_accel).max(0.05);
        self.segments.push(Segment { samples, duration });
    }

    /// Joint values `t` seconds after the start (the end pose once `t` passes the duration).
    pub fn sample(&self, t: f32, out: &mut Vec<f32>) {
        let mut t = t.max(0.0);
        for (i, seg) in self.segments.iter().enumerate() {
            if t <= seg.duration || i + 1 == self.segments.len() {
                let tau = (t / seg.duration).clamp(0.0, 1.0);
                let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
                let x = s * (seg.samples.len() - 1) as f32;
                let k = (x.floor() as usize).min(seg.samples.len().saturating_sub(2));
                let f = x - k as f32;
                let a = &seg.samples[k];
                let b = seg.samples.get(k + 1).unwrap_or(a);
                out.clear();
                out.extend(a.iter().zip(b).map(|(a, b)| a + (b - a) * f));
                return;
            }
            t -= seg.duration;
        }
    }

    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }
}

/// Angle wrapped to (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    let mut x = a % tau;
    if x > std::f32::consts::PI {
        x -= tau;
    } else if x <= -std::f32::consts::PI {
        x += tau;
    }
    x
}
