//! The headless renderer: one render path shared by tests, previews and videos.

use super::camera::view_proj;
use super::error::RenderError;
use super::frame::MeshLibrary;
use super::frame::{FrameScene, TextItem};
use super::globals::SceneGlobals;
use super::gpu::{Gpu, adapter_summary};
use super::instances::{Batch, Instance, InstanceLists};
use super::mesh::MeshSet;
use super::options::RenderOptions;
use super::overlay::OverlayPainter;
use super::pipelines::{COLOUR_FORMAT, DEPTH_FORMAT, Pipelines};
use super::post::{PostProcess, Source, Span, spans};
use super::readback::{Readback, SYNC_SLOT};
use super::shadow_fit;
use glam::Mat4;
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

/// What the read-back of a submitted frame still needs: its texts, laid out at read-back time.
#[derive(Default)]
struct PendingTexts {
    texts: Vec<TextItem>,
    view_proj: Mat4,
    /// The inset's pixels (RGBA8), its size and where it goes, drawn over the frame.
    inset: Option<(image::RgbaImage, u32, u32)>,
}

/// Draws [`FrameScene`]s into `width` x `height` RGBA8 sRGB images.
///
/// The GPU draws the lit scene; FXAA and the text overlay are applied on the CPU while the
/// image is read back (cheaper than full-screen passes on a software rasterizer).
///
/// Hazard: one renderer owns one wgpu device; create it once and reuse it for all frames
/// (creating devices per frame leaks driver threads on some software drivers).
pub struct Renderer {
    gpu: Gpu,
    width: u32,
    height: u32,
    options: RenderOptions,
    pipelines: Pipelines,
    meshes: MeshSet,
    vertex_buf: wgpu::Buffer,
    index_buf: wgpu::Buffer,
    instance_buf: wgpu::Buffer,
    instance_cap: usize,
    globals_buf: wgpu::Buffer,
    scene_bg: wgpu::BindGroup,
    shadow_bg: wgpu::BindGroup,
    shadow_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    output: wgpu::Texture,
    output_view: wgpu::TextureView,
    lists: InstanceLists,
    overlay: OverlayPainter,
    /// Runs of the overlay canvas that hold anything (follows `overlay`).
    overlay_spans: Vec<Span>,
    post: PostProcess,
    readback: Readback,
    /// Per read-back slot: the texts of the frame in flight there.
    pending: [PendingTexts; 3],
    /// Next pipelined slot (0 or 1) and whether the other one holds an unread frame.
    pipe_next: usize,
    errors: Arc<Mutex<Vec<String>>>,
    /// Renders insets (its own device, made on the first frame with an inset).
    inset_renderer: Option<Box<Renderer>>,
}

fn texture(
    device: &wgpu::Device,
    label: &str,
    (w, h): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

fn linear_to_srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

fn instance_buffer(device: &wgpu::Device, cap: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("instances"),
        size: (cap * std::mem::size_of::<Instance>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// The vertex and index buffers holding a mesh set.
fn mesh_buffers(device: &wgpu::Device, meshes: &MeshSet) -> (wgpu::Buffer, wgpu::Buffer) {
    let vertex_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("mesh vertices"),
        contents: bytemuck::cast_slice(&meshes.vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("mesh indices"),
        contents: bytemuck::cast_slice(&meshes.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    (vertex_buf, index_buf)
}

impl Renderer {
    /// Opens the best adapter and builds all GPU resources for `width` x `height` images.
    ///
    /// Fails with [`RenderError::InvalidSize`] for zero or odd sizes (H.264 yuv420p needs even
    /// sizes) and [`RenderError::NoAdapter`] when neither a GPU nor a software driver is present.
    pub fn new(width: u32, height: u32, options: RenderOptions) -> Result<Self, RenderError> {
        if width == 0 || height == 0 || !width.is_multiple_of(2) || !height.is_multiple_of(2) {
            return Err(RenderError::InvalidSize {
                width,
                height,
                max: 8192,
            });
        }
        let gpu = Gpu::new()?;
        let max = gpu.device.limits().max_texture_dimension_2d;
        let shadow_size = options.shadow_map_size.clamp(256, max);
        if width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        let options = RenderOptions {
            shadow_map_size: shadow_size,
            ..options
        };
        let errors = Arc::new(Mutex::new(Vec::new()));
        {
            let errors = errors.clone();
            gpu.device
                .on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                    if let Ok(mut v) = errors.lock() {
                        v.push(e.to_string());
                    }
                }));
        }
        let device = &gpu.device;
        let pipelines = Pipelines::new(device, options.shadows);
        let meshes = MeshSet::build(&MeshLibrary::default());
        let (vertex_buf, index_buf) = mesh_buffers(device, &meshes);
        let instance_cap = 256;
        let instance_buf = instance_buffer(device, instance_cap);
        let uniform = |label, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let globals_buf = uniform("scene globals", std::mem::size_of::<SceneGlobals>());
        use wgpu::TextureUsages as U;
        let size = (width, height);
        let shadow_tex = texture(
            device,
            "shadow map",
            (shadow_size, shadow_size),
            DEPTH_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        let depth_tex = texture(device, "depth", size, DEPTH_FORMAT, U::RENDER_ATTACHMENT);
        let output = texture(
            device,
            "output",
            size,
            COLOUR_FORMAT,
            U::RENDER_ATTACHMENT | U::COPY_SRC,
        );
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let shadow_view = view(&shadow_tex);
        let compare = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow compare"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let scene_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &pipelines.scene_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: globals_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&shadow_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&compare),
                },
            ],
        });
        let shadow_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &pipelines.shadow_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals_buf.as_entire_binding(),
            }],
        });
        let readback = Readback::new(device, width, height);
        let output_view = view(&output);
        let depth_view = view(&depth_tex);
        let overlay = OverlayPainter::new(width, height)?;
        Ok(Self {
            width,
            height,
            options,
            pipelines,
            meshes,
            vertex_buf,
            index_buf,
            instance_buf,
            instance_cap,
            globals_buf,
            scene_bg,
            shadow_bg,
            shadow_view,
            depth_view,
            output,
            output_view,
            lists: InstanceLists::default(),
            overlay,
            overlay_spans: Vec::new(),
            post: PostProcess::default(),
            readback,
            pending: Default::default(),
            inset_renderer: None,
            pipe_next: 0,
            errors,
            gpu,
        })
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// The adapter in use, for logs: e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu, ...)`.
    pub fn adapter_summary(&self) -> String {
        adapter_summary(&self.gpu.info)
    }

    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.gpu.info
    }

    fn take_gpu_error(&self) -> Result<(), RenderError> {
        let mut v = self
            .errors
            .lock()
            .map_err(|_| RenderError::Gpu("error log poisoned".into()))?;
        if v.is_empty() {
            Ok(())
        } else {
            Err(RenderError::Gpu(std::mem::take(&mut *v).join("; ")))
        }
    }

    /// Uploads the frame's data and records the shadow and lit passes into the output texture.
    fn encode(&mut self, scene: &FrameScene) -> wgpu::CommandEncoder {
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        let aspect = self.width as f32 / self.height as f32;
        if scene.meshes.key != self.meshes.library_key {
            self.meshes = MeshSet::build(&scene.meshes);
            (self.vertex_buf, self.index_buf) = mesh_buffers(device, &self.meshes);
        }
        self.lists.rebuild(&scene.items, scene.camera.eye);
        if self.lists.instances.len() > self.instance_cap {
            self.instance_cap = self.lists.instances.len().next_power_of_two();
            self.instance_buf = instance_buffer(device, self.instance_cap);
        }
        if !self.lists.instances.is_empty() {
            queue.write_buffer(
                &self.instance_buf,
                0,
                bytemuck::cast_slice(&self.lists.instances),
            );
        }
        let light = shadow_fit::fit(&scene.lighting, &self.lists, self.options.shadow_map_size);
        let globals = SceneGlobals::new(scene, aspect, self.options.shadow_map_size, &light);
        queue.write_buffer(&self.globals_buf, 0, bytemuck::bytes_of(&globals));

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        let meshes = &self.meshes;
        let draw = |pass: &mut wgpu::RenderPass, b: &Batch| {
            // A library mesh the frame's library lacks is not drawn (the scene checked ids).
            let Some(r) = meshes.range(b.mesh) else {
                return;
            };
            pass.draw_indexed(
                r.first_index..r.first_index + r.index_count,
                r.base_vertex,
                b.first..b.first + b.count,
            );
        };
        if self.options.shadows {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            {
                pass.set_pipeline(&self.pipelines.shadow);
                pass.set_bind_group(0, &self.shadow_bg, &[]);
                pass.set_vertex_buffer(0, self.vertex_buf.slice(..));
                pass.set_vertex_buffer(1, self.instance_buf.slice(..));
                pass.set_index_buffer(self.index_buf.slice(..), wgpu::IndexFormat::Uint32);
                for b in &self.lists.opaque[..self.lists.opaque_casters] {
                    draw(&mut pass, b);
                }
                for b in &self.lists.translucent_casters {
                    draw(&mut pass, b);
                }
            }
        }
        {
            // The lit target holds sRGB-encoded values: encode the linear clear colour.
            let c = scene.clear_colour.map(linear_to_srgb);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lit"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.output_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: c.x as f64,
                            g: c.y as f64,
                            b: c.z as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.scene_bg, &[]);
            pass.set_vertex_buffer(0, self.vertex_buf.slice(..));
            pass.set_vertex_buffer(1, self.instance_buf.slice(..));
            pass.set_index_buffer(self.index_buf.slice(..), wgpu::IndexFormat::Uint32);
            pass.set_pipeline(&self.pipelines.opaque);
            for b in &self.lists.opaque {
                draw(&mut pass, b);
            }
            if !self.lists.translucent.is_empty() {
                pass.set_pipeline(&self.pipelines.translucent);
                for b in &self.lists.translucent {
                    draw(&mut pass, b);
                }
            }
        }
        encoder
    }

    /// Renders `scene` and reads it back: RGBA8, sRGB-encoded, row 0 at the top.
    pub fn render_to_image(&mut self, scene: &FrameScene) -> Result<image::RgbaImage, RenderError> {
        let mut pixels = Vec::new();
        self.render_slot(scene, SYNC_SLOT)?;
        self.read_slot(SYNC_SLOT, &mut pixels)?;
        self.take_gpu_error()?;
        image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| RenderError::Map("read-back size mismatch".into()))
    }

    fn render_slot(&mut self, scene: &FrameScene, slot: usize) -> Result<(), RenderError> {
        let mut encoder = self.encode(scene);
        self.readback.encode_copy(&mut encoder, &self.output, slot);
        let index = self.gpu.queue.submit([encoder.finish()]);
        self.readback.start_map(slot, index);
        let inset = match &scene.inset {
            Some(inset) => Some(self.render_inset(inset)?),
            None => None,
        };
        let pending = &mut self.pending[slot];
        pending.texts.clone_from(&scene.texts);
        pending.view_proj = view_proj(&scene.camera, self.width as f32 / self.height as f32);
        pending.inset = inset;
        self.take_gpu_error()
    }

    /// Renders an inset at its size and says where its top-left corner goes.
    fn render_inset(
        &mut self,
        inset: &super::frame::Inset,
    ) -> Result<(image::RgbaImage, u32, u32), RenderError> {
        let even = |v: f32| ((v.round() as u32) / 2 * 2).max(2);
        let w = even(self.width as f32 * inset.width_fraction.clamp(0.1, 0.6));
        let h = even(w as f32 * self.height as f32 / self.width as f32);
        if self
            .inset_renderer
            .as_ref()
            .is_none_or(|r| (r.width, r.height) != (w, h))
        {
            self.inset_renderer = Some(Box::new(Renderer::new(w, h, self.options.clone())?));
        }
        let Some(renderer) = self.inset_renderer.as_mut() else {
            return Err(RenderError::Map("inset renderer missing".into()));
        };
        let image = renderer.render_to_image(&inset.scene)?;
        let margin = (self.height / 40).max(2);
        use crate::scene::Corner;
        let x = match inset.corner {
            Corner::TopLeft | Corner::BottomLeft => margin,
            Corner::TopRight | Corner::BottomRight => self.width.saturating_sub(w + margin),
        };
        let y = match inset.corner {
            Corner::TopLeft | Corner::TopRight => margin,
            Corner::BottomLeft | Corner::BottomRight => self.height.saturating_sub(h + margin),
        };
        Ok((image, x, y))
    }

    /// Waits for `slot`'s frame and writes it, post-processed, into `out` (resized).
    ///
    /// The overlay is laid out here, not at submit time: with two frames in flight the
    /// painter must follow the read-back order, or frame N-1 would get frame N's texts.
    fn read_slot(&mut self, slot: usize, out: &mut Vec<u8>) -> Result<(), RenderError> {
        let pending = &self.pending[slot];
        if self.overlay.update(&pending.texts, &pending.view_proj) {
            spans(&self.overlay.canvas, &mut self.overlay_spans);
        }
        let (width, height) = (self.width as usize, self.height as usize);
        out.resize(width * height * 4, 0);
        let overlay = self
            .overlay
            .has_content
            .then_some((&self.overlay.canvas, self.overlay_spans.as_slice()));
        let fxaa = self.options.anti_aliasing;
        let post = &mut self.post;
        self.readback
            .finish(&self.gpu.device, slot, |pixels, stride| {
                let src = Source {
                    pixels,
                    stride,
                    width,
                    height,
                };
                post.run(&src, out, fxaa, overlay);
            })?;
        if let Some((image, x, y)) = &self.pending[slot].inset {
            paste_framed(out, self.width, self.height, image, *x, *y);
        }
        Ok(())
    }

    /// Pipelined render for video: submits `scene` (frame N) and, while it renders, waits for
    /// and copies out the *previous* frame (N-1) into `out` (tightly packed RGBA8 sRGB).
    ///
    /// Returns `true` when `out` was filled (false on the first call). After the last frame
    /// call [`Renderer::finish_pipelined`] to get it. Hazard: frames come out one call late.
    pub fn render_pipelined(
        &mut self,
        scene: &FrameScene,
        out: &mut Vec<u8>,
    ) -> Result<bool, RenderError> {
        let slot = self.pipe_next;
        let other = slot ^ 1;
        if self.readback.is_pending(slot) {
            // Cannot happen with alternating use, but never overwrite an unread frame.
            self.read_slot(slot, out)?;
        }
        self.render_slot(scene, slot)?;
        self.pipe_next = other;
        if self.readback.is_pending(other) {
            self.read_slot(other, out)?;
            return Ok(true);
        }
        Ok(false)
    }

    /// Reads the last frame still in flight from [`Renderer::render_pipelined`], if any.
    pub fn finish_pipelined(&mut self, out: &mut Vec<u8>) -> Result<bool, RenderError> {
        let last = self.pipe_next ^ 1;
        if self.readback.is_pending(last) {
            self.read_slot(last, out)?;
            return Ok(true);
        }
        Ok(false)
    }
}

/// Copies `image` into the RGBA8 frame `out` at (x, y) inside a 2 px white frame.
fn paste_framed(out: &mut [u8], width: u32, height: u32, image: &image::RgbaImage, x: u32, y: u32) {
    let (w, h) = image.dimensions();
    let border = 2i64;
    for row in -border..h as i64 + border {
        let oy = y as i64 + row;
        if oy < 0 || oy >= height as i64 {
            continue;
        }
        for col in -border..w as i64 + border {
            let ox = x as i64 + col;
            if ox < 0 || ox >= width as i64 {
                continue;
            }
            let at = (oy as usize * width as usize + ox as usize) * 4;
            let inside = row >= 0 && col >= 0 && row < h as i64 && col < w as i64;
            let px = if inside {
                image.get_pixel(col as u32, row as u32).0
            } else {
                [255, 255, 255, 255]
            };
            out[at..at + 4].copy_from_slice(&px);
        }
    }
}
