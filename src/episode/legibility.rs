//! What a participant can follow in a stimulus video (issue 15): lines that take turns,
//! captions on screen for their reading time, and no long stretch where nothing moves and
//! nobody speaks. Computed for every rendered condition, written into the manifest and
//! printed as warnings at the end of a render.

use serde::{Deserialize, Serialize};

use crate::world::{BodyPose, World};

use super::demo::SpokenLine;

/// The longest still stretch a stimulus may have (seconds).
pub const MAX_STILL_S: f64 = 5.0;

/// A body counts as moving between two frames when it moved more than this (metres) ...
const MOVE_EPS_M: f32 = 0.0005;
/// ... or turned by more than this (the quaternion's components, about 0.1°).
const TURN_EPS: f32 = 0.001;

/// The legibility figures of one video.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Legibility {
    /// Lines spoken in the video.
    pub lines: usize,
    /// Lines that start before the previous line's caption has ended (must be 0).
    pub overlapping_lines: usize,
    /// Lines whose caption the end of the video cuts before its reading time (must be 0).
    pub lines_cut_short: usize,
    /// The smallest margin of a caption's time on screen over its reading time
    /// (max(1.5 s, characters / 17 per second)), seconds; ≥ 0 when every caption can be read.
    pub shortest_caption_margin_s: Option<f64>,
    /// The longest stretch without motion or speech, seconds, and where it starts.
    pub longest_still_s: f64,
    pub longest_still_from_s: f64,
    /// The smallest length on screen of any item lying somewhere (not held) in any frame,
    /// pixels (issue 16: at least [`MIN_ITEM_PX`]), which item and when.
    #[serde(default)]
    pub smallest_item_px: Option<f64>,
    #[serde(default)]
    pub smallest_item: String,
    #[serde(default)]
    pub smallest_item_at_s: f64,
    /// Frames with a speech bubble partly outside the frame (must be 0).
    #[serde(default)]
    pub frames_bubble_clipped: usize,
    /// Frames with a bubble over a face or another bubble (must be 0).
    #[serde(default)]
    pub frames_bubble_overlapping: usize,
    /// Frames in which a part of the human and a link of the arm overlap (must be 0).
    #[serde(default)]
    pub frames_interpenetrating: usize,
}

/// The smallest an item may appear, pixels on its long side.
pub const MIN_ITEM_PX: f64 = 40.0;

impl Legibility {
    /// The figures from an episode's lines, the video's length and which frames showed
    /// motion (`moving[i]`: frame i differs from frame i − 1), at `fps`.
    pub fn measure(lines: &[SpokenLine], video_s: f64, moving: &[bool], fps: u32) -> Self {
        let mut out = Self {
            lines: lines.len(),
            ..Self::default()
        };
        let mut previous_end: Option<f64> = None;
        for l in lines {
            if previous_end.is_some_and(|end| l.time_s < end - 1e-6) {
                out.overlapping_lines += 1;
            }
            previous_end = Some(l.time_s + l.duration_s);
            let shown = l.duration_s.min((video_s - l.time_s).max(0.0));
            let margin = shown - crate::video::reading_seconds(&l.text);
            if l.time_s + l.duration_s > video_s + 1e-6 {
                out.lines_cut_short += 1;
            }
            out.shortest_caption_margin_s = Some(
                out.shortest_caption_margin_s
                    .map_or(margin, |m: f64| m.min(margin)),
            );
        }
        let dt = 1.0 / fps.max(1) as f64;
        let (mut run_start, mut best, mut best_from) = (None::<usize>, 0.0, 0.0);
        for (i, &m) in moving.iter().enumerate() {
            let t = i as f64 * dt;
            let still = !m && !lines.iter().any(|l| l.shown_at(t));
            match (still, run_start) {
                (true, None) => run_start = Some(i),
                (false, Some(s)) => {
                    let len = (i - s) as f64 * dt;
                    if len > best {
                        (best, best_from) = (len, s as f64 * dt);
                    }
                    run_start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = run_start {
            let len = (moving.len() - s) as f64 * dt;
            if len > best {
                (best, best_from) = (len, s as f64 * dt);
            }
        }
        out.longest_still_s = best;
        out.longest_still_from_s = best_from;
        out
    }

    /// Adds what the frame track saw (item sizes, bubble layout) at `fps`.
    pub fn with_frames(
        mut self,
        track: &MotionTrack,
        scene: &crate::scene::Scene,
        fps: u32,
    ) -> Self {
        if let Some((px, item, frame)) = track.smallest_item {
            self.smallest_item_px = Some(f64::from(px));
            self.smallest_item = scene
                .file
                .items
                .get(item)
                .map(|i| i.id.clone())
                .unwrap_or_default();
            self.smallest_item_at_s = frame as f64 / fps.max(1) as f64;
        }
        self.frames_bubble_clipped = track.bubble_clipped;
        self.frames_bubble_overlapping = track.bubble_overlapping;
        self.frames_interpenetrating = track.interpenetrating;
        self
    }

    /// What a researcher should look at before showing the video, one sentence each.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let Some(px) = self.smallest_item_px.filter(|px| *px < MIN_ITEM_PX) {
            w.push(format!(
                "item \"{}\" is only {px:.0} px long on screen at {:.1} s (at least {MIN_ITEM_PX:.0} px needed to tell it apart)",
                self.smallest_item, self.smallest_item_at_s
            ));
        }
        if self.frames_bubble_clipped > 0 {
            w.push(format!(
                "a speech bubble is cut by the frame's edge in {} frame(s)",
                self.frames_bubble_clipped
            ));
        }
        if self.frames_interpenetrating > 0 {
            w.push(format!(
                "the human and the robot arm pass through each other in {} frame(s)",
                self.frames_interpenetrating
            ));
        }
        if self.frames_bubble_overlapping > 0 {
            w.push(format!(
                "a speech bubble covers a face or another bubble in {} frame(s)",
                self.frames_bubble_overlapping
            ));
        }
        if self.overlapping_lines > 0 {
            w.push(format!(
                "{} line(s) start before the previous caption has ended",
                self.overlapping_lines
            ));
        }
        if self.lines_cut_short > 0 {
            w.push(format!(
                "{} line(s) are cut short by the end of the video",
                self.lines_cut_short
            ));
        }
        if let Some(m) = self.shortest_caption_margin_s.filter(|m| *m < -1e-6) {
            w.push(format!(
                "a caption is on screen {:.2} s less than its reading time",
                -m
            ));
        }
        if self.longest_still_s > MAX_STILL_S {
            w.push(format!(
                "nothing moves and nobody speaks for {:.1} s from {:.1} s",
                self.longest_still_s, self.longest_still_from_s
            ));
        }
        w
    }
}

/// Whether anything visible moved between two snapshots of the bodies.
pub fn moved(before: &[BodyPose], after: &[BodyPose]) -> bool {
    before.len() != after.len()
        || before.iter().zip(after).any(|(a, b)| {
            let d = (0..3).map(|i| (a.position[i] - b.position[i]).abs());
            let r = (0..4).map(|i| (a.rotation[i] - b.rotation[i]).abs());
            d.fold(0.0f32, f32::max) > MOVE_EPS_M || r.fold(0.0f32, f32::max) > TURN_EPS
        })
}

/// What each frame shows that a participant must be able to see: motion, item sizes, bubble
/// layout. Fed by the frame recorder.
pub struct MotionTrack {
    last: Option<Vec<BodyPose>>,
    pub moving: Vec<bool>,
    /// The smallest item length seen: pixels, item index, frame.
    pub smallest_item: Option<(f32, usize, usize)>,
    pub bubble_clipped: usize,
    pub bubble_overlapping: usize,
    pub interpenetrating: usize,
    bubbles: Option<crate::render::BubbleAudit>,
}

impl MotionTrack {
    /// A track for videos of `width` x `height`; bubbles are laid out as the renderer does.
    pub fn new(width: u32, height: u32) -> Result<Self, crate::render::RenderError> {
        Ok(Self {
            last: None,
            moving: Vec::new(),
            smallest_item: None,
            bubble_clipped: 0,
            bubble_overlapping: 0,
            interpenetrating: 0,
            bubbles: Some(crate::render::BubbleAudit::new(width, height)?),
        })
    }

    /// Records one frame: the world at that instant and what the video draws of it.
    pub fn on_frame(
        &mut self,
        world: &World,
        camera: &crate::scene::CameraSpec,
        frame: &crate::render::FrameScene,
    ) {
        let index = self.moving.len();
        let now = world.body_poses();
        self.moving
            .push(self.last.as_ref().is_none_or(|last| moved(last, &now)));
        self.last = Some(now);
        self.interpenetrating += usize::from(world.human_arm_penetration().is_some());
        let sizes = crate::render::world_view::item_pixel_sizes(world, camera);
        for (item, px) in sizes.into_iter().enumerate() {
            // Items at rest: one in a hand or the gripper is partly hidden by it whatever
            // its size, and is told by where it came from and goes.
            let held = world.items.get(item).is_none_or(|i| i.held.is_some());
            if !held && self.smallest_item.is_none_or(|(best, _, _)| px < best) {
                self.smallest_item = Some((px, item, index));
            }
        }
        if let Some(audit) = &mut self.bubbles {
            let report = audit.audit(frame);
            self.bubble_clipped += usize::from(report.clipped > 0);
            self.bubble_overlapping += usize::from(report.overlapping > 0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(t: f64, d: f64, text: &str) -> SpokenLine {
        SpokenLine {
            time_s: t,
            speaker: "Robot".into(),
            text: text.into(),
            duration_s: d,
        }
    }

    #[test]
    fn overlaps_cuts_short_captions_and_still_stretches_are_counted() {
        let lines = [
            line(1.0, 2.0, "Hello there."),
            line(2.5, 1.0, "Too soon and too short."),
            line(9.5, 2.0, "Cut."),
        ];
        let mut moving = vec![true; 300];
        for m in &mut moving[120..285] {
            *m = false;
        }
        let l = Legibility::measure(&lines, 10.0, &moving, 30);
        assert_eq!(l.overlapping_lines, 1);
        assert_eq!(l.lines_cut_short, 1);
        assert!(l.shortest_caption_margin_s.unwrap() < -0.3);
        // Still from 4.0 s (frame 120) to 9.5 s, where the last line starts.
        assert!((l.longest_still_s - 5.5).abs() < 0.05, "{l:?}");
        assert!((l.longest_still_from_s - 4.0).abs() < 0.05);
        assert_eq!(l.warnings().len(), 4);
    }
}
