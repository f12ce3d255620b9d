//! Texture-to-buffer read-back, single-shot or double-buffered.
//!
//! Copies need `bytes_per_row` aligned to 256 bytes ([`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`]);
//! the reader of [`Readback::finish`] gets the padded rows and strips the padding.

use super::error::RenderError;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long to wait for the GPU before declaring it hung.
const WAIT: Duration = Duration::from_secs(60);

type MapState = Arc<Mutex<Option<Result<(), String>>>>;

struct Slot {
    buffer: wgpu::Buffer,
    state: MapState,
    submission: Option<wgpu::SubmissionIndex>,
}

/// Staging buffers: slots 0 and 1 alternate for pipelined frames, slot 2 serves one-shot reads.
pub struct Readback {
    slots: [Slot; 3],
    width: u32,
    height: u32,
    padded_row: u32,
}

pub const SYNC_SLOT: usize = 2;

impl Readback {
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let unpadded = width * 4;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = unpadded.div_ceil(align) * align;
        let slot = |i: usize| Slot {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(["readback 0", "readback 1", "readback sync"][i]),
                size: padded_row as u64 * height as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }),
            state: Arc::new(Mutex::new(None)),
            submission: None,
        };
        Self {
            slots: [slot(0), slot(1), slot(2)],
            width,
            height,
            padded_row,
        }
    }

    pub fn is_pending(&self, slot: usize) -> bool {
        self.slots[slot].submission.is_some()
    }

    /// Records the copy of `texture` into `slot`'s buffer.
    pub fn encode_copy(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        slot: usize,
    ) {
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.slots[slot].buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// After the copy was submitted: requests the mapping (completes during a later poll).
    pub fn start_map(&mut self, slot: usize, submission: wgpu::SubmissionIndex) {
        let s = &mut self.slots[slot];
        let state = s.state.clone();
        if let Ok(mut g) = state.lock() {
            *g = None;
        }
        s.buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            if let Ok(mut g) = state.lock() {
                *g = Some(result.map_err(|e| e.to_string()));
            }
        });
        s.submission = Some(submission);
    }

    /// Waits for `slot`'s copy, hands the mapped bytes (rows `padded_row` bytes apart) to
    /// `read`, then unmaps.
    pub fn finish<T>(
        &mut self,
        device: &wgpu::Device,
        slot: usize,
        read: impl FnOnce(&[u8], usize) -> T,
    ) -> Result<T, RenderError> {
        let s = &mut self.slots[slot];
        let Some(submission) = s.submission.take() else {
            return Err(RenderError::Map(
                "no frame was submitted to this slot".into(),
            ));
        };
        let done = |st: &MapState| st.lock().map(|g| g.is_some()).unwrap_or(true);
        if !done(&s.state) {
            device.poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: Some(WAIT),
            })?;
        }
        // The callback runs inside poll; poll once more without blocking if it has not yet.
        if !done(&s.state) {
            device.poll(wgpu::PollType::Poll)?;
        }
        let result = s
            .state
            .lock()
            .map_err(|_| RenderError::Map("map state poisoned".into()))?
            .take();
        match result {
            Some(Ok(())) => {}
            Some(Err(e)) => return Err(RenderError::Map(e)),
            None => return Err(RenderError::Map("buffer mapping did not complete".into())),
        }
        let value = {
            let view = s
                .buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Map(e.to_string()))?;
            read(&view, self.padded_row as usize)
        };
        s.buffer.unmap();
        Ok(value)
    }
}
