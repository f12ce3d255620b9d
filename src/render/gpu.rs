//! Adapter selection and device creation: a headless wgpu device, no window, no surface.

use super::error::RenderError;

/// The device, its queue and a description of the adapter behind them.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
}

/// Rank adapters: real GPUs first, then software (lavapipe preferred over GL llvmpipe).
fn score(info: &wgpu::AdapterInfo) -> u32 {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 50,
        wgpu::DeviceType::IntegratedGpu => 40,
        wgpu::DeviceType::VirtualGpu => 30,
        wgpu::DeviceType::Other => 20,
        wgpu::DeviceType::Cpu => 10,
    };
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 1,
        _ => 0,
    };
    kind + backend
}

/// One-line summary of an adapter, for logs: name, backend, device type, driver.
pub fn adapter_summary(info: &wgpu::AdapterInfo) -> String {
    format!(
        "{} ({:?}, {:?}, driver {} {})",
        info.name, info.backend, info.device_type, info.driver, info.driver_info
    )
    .trim_end()
    .to_string()
}

impl Gpu {
    /// Picks the best adapter present (GPU, else lavapipe, else GL/llvmpipe) and opens a device.
    /// `WGPU_BACKEND=gl` or `=vulkan` restricts the search.
    ///
    /// The GL backend is only searched when no Vulkan (or Metal, DX12) adapter exists: probing
    /// it loads EGL and connects to Wayland, which takes time and prints warnings on headless
    /// machines. Hazard: a GPU reachable only through GL is therefore not found when lavapipe
    /// is installed; force it with `WGPU_BACKEND=gl`. May set `XDG_RUNTIME_DIR` (see
    /// [`super::process_env::prepare_process_env`]). Enumerating adapters loads every installed
    /// driver of the searched backends; a broken GPU driver can take a second or print warnings.
    pub fn new() -> Result<Self, RenderError> {
        super::process_env::prepare_process_env();
        let searches = match wgpu::Backends::from_env() {
            Some(forced) => vec![forced],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
        };
        let mut best = None;
        for backends in searches {
            // The other WGPU_* variables (validation flags, GL options) still apply.
            let desc = wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
            };
            let instance = wgpu::Instance::new(desc);
            let adapters = pollster::block_on(instance.enumerate_adapters(backends));
            best = adapters.into_iter().max_by_key(|a| score(&a.get_info()));
            if best.is_some() {
                break;
            }
        }
        let adapter = best.ok_or(RenderError::NoAdapter)?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("virtuesim"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|source| RenderError::RequestDevice {
            adapter: adapter_summary(&info),
            source,
        })?;
        Ok(Self {
            device,
            queue,
            info,
        })
    }
}
