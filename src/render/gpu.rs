//! The offscreen renderer: a wgpu device on the best adapter found (a GPU if there is one,
//! else Mesa's software rasterisers, lavapipe on Vulkan or llvmpipe on GL), one pipeline with
//! Lambert shading under a directional light plus ambient, a depth buffer and 4x multisampling
//! where the adapter has it; frames are drawn into a texture and read back as RGBA.

use super::camera::CameraModel;
use super::draw::{DrawScene, Rgb, BACKGROUND};
use super::mesh::Mesh;
use super::RenderError;
use image::RgbaImage;
use rapier3d::glamx::DVec3;
use std::sync::Arc;

/// Largest image side accepted, whatever the adapter allows (px).
pub const MAX_SIDE: u32 = 8192;
/// Unit direction towards the light, in the world (from the robot's side, above).
pub const LIGHT_DIRECTION: [f64; 3] = [-0.38, -0.52, 0.76];
/// Ambient share of the shading (the rest is diffuse).
pub const AMBIENT: f32 = 0.32;

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Which graphics API to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The best adapter on Vulkan or GL: GPUs before software, Vulkan before GL.
    #[default]
    Auto,
    /// Vulkan only (on a bare machine: Mesa's lavapipe).
    Vulkan,
    /// OpenGL (ES) through EGL only (on a bare machine: Mesa's llvmpipe).
    Gl,
}

impl Backend {
    /// The names accepted on the command line.
    pub const NAMES: &'static str = "auto, vulkan, gl";

    fn backends(self) -> wgpu::Backends {
        match self {
            Backend::Auto => wgpu::Backends::VULKAN | wgpu::Backends::GL,
            Backend::Vulkan => wgpu::Backends::VULKAN,
            Backend::Gl => wgpu::Backends::GL,
        }
    }

    /// What to install when this choice finds no adapter (Debian package names).
    pub fn install_hint(self) -> &'static str {
        match self {
            Backend::Auto => {
                "install Mesa's drivers: apt-get install mesa-vulkan-drivers libegl1 libgl1-mesa-dri"
            }
            Backend::Vulkan => {
                "install a Vulkan driver, e.g. Mesa's lavapipe: apt-get install mesa-vulkan-drivers"
            }
            Backend::Gl => "install EGL and Mesa's GL drivers: apt-get install libegl1 libgl1-mesa-dri",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = RenderError;
    fn from_str(s: &str) -> Result<Backend, RenderError> {
        match s {
            "auto" => Ok(Backend::Auto),
            "vulkan" => Ok(Backend::Vulkan),
            "gl" => Ok(Backend::Gl),
            _ => Err(RenderError::UnknownBackend(s.to_string())),
        }
    }
}

/// Options of a renderer.
#[derive(Clone, Copy, Debug, Default)]
pub struct RendererOptions {
    /// Graphics API.
    pub backend: Backend,
    /// Multisampling: 4 (where the adapter has it) or 1; `None`: 4 on a GPU, 1 on a software
    /// rasteriser (where 4 samples cost four times the time).
    pub samples: Option<u32>,
}

/// The adapter a renderer runs on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterDescription {
    /// The adapter's name (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub name: String,
    /// The API ("Vulkan", "Gl").
    pub backend: String,
    /// Kind of device ("Cpu", "DiscreteGpu", ...).
    pub device_type: String,
    /// Driver name and version, where the driver reports them.
    pub driver: String,
}

impl std::fmt::Display for AdapterDescription {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({}, {}", self.name, self.backend, self.device_type)?;
        if !self.driver.is_empty() {
            write!(f, ", {}", self.driver)?;
        }
        write!(f, ")")
    }
}

fn describe(info: &wgpu::AdapterInfo) -> AdapterDescription {
    let driver = [info.driver.as_str(), info.driver_info.as_str()]
        .iter()
        .filter(|s| !s.is_empty())
        .copied()
        .collect::<Vec<_>>()
        .join(" ");
    AdapterDescription {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver,
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
    color: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
}

const SHADER: &str = r#"
struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit direction towards the light; w: ambient share.
    light: vec4<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
};

@vertex
fn vs_main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
) -> VertexOut {
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    // Light the side that faces the camera (meshes from files may wind either way).
    if (dot(n, globals.eye.xyz - in.world) < 0.0) {
        n = -n;
    }
    let diffuse = max(dot(n, globals.light.xyz), 0.0);
    let shade = globals.light.w + (1.0 - globals.light.w) * diffuse;
    return vec4<f32>(in.color * shade, 1.0);
}
"#;

/// sRGB channel (0..255) to linear (0..1).
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear(c: Rgb) -> [f32; 3] {
    c.map(srgb_to_linear)
}

struct Targets {
    width: u32,
    height: u32,
    padded_row: u32,
    multisampled: Option<wgpu::TextureView>,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    depth: wgpu::TextureView,
    readback: wgpu::Buffer,
}

/// An offscreen renderer on one adapter. Start-up (adapter, device, pipeline) happens once;
/// each [`render`](Renderer::render) draws one frame and reads it back.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: AdapterDescription,
    pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    samples: u32,
    max_side: u32,
    targets: Option<Targets>,
    vertices: Option<(wgpu::Buffer, u64)>,
    sphere: Arc<Mesh>,
    scratch: Vec<Vertex>,
}

/// Order of preference: GPUs before software rasterisers; on a GPU Vulkan before GL; in
/// software GL (llvmpipe, present wherever Mesa's GL drivers are) before Vulkan (lavapipe,
/// which needs `mesa-vulkan-drivers`); the two measured alike here.
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let vulkan = info.backend == wgpu::Backend::Vulkan;
    let api = if vulkan == (kind < 4) { 0 } else { 1 };
    (kind, api)
}

/// Keeps Mesa's Vulkan device-selection layer (which probes for a Wayland or X display and
/// complains on stderr when there is none) out of the way, by setting `NODEVICE_SELECT=1`
/// unless the environment sets it. Call it before other threads start (e.g. first thing in a
/// command); the renderer ranks adapters itself.
pub fn quiet_vulkan_device_select() {
    if std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}

impl Renderer {
    /// Starts a renderer on the best adapter that the options allow.
    pub fn new(options: RendererOptions) -> Result<Renderer, RenderError> {
        let choice = options.backend;
        if let Some(n) = options.samples {
            if n != 1 && n != 4 {
                return Err(RenderError::Samples(n));
            }
        }
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = choice.backends();
        desc.flags = wgpu::InstanceFlags::empty();
        let instance = wgpu::Instance::new(desc);
        let mut adapters = pollster::block_on(instance.enumerate_adapters(choice.backends()));
        adapters.sort_by_key(|a| rank(&a.get_info()));
        let Some(adapter) = adapters.into_iter().next() else {
            return Err(RenderError::NoAdapter {
                tried: match choice {
                    Backend::Auto => "Vulkan and GL",
                    Backend::Vulkan => "Vulkan",
                    Backend::Gl => "GL",
                },
                hint: choice.install_hint(),
            });
        };
        let info = describe(&adapter.get_info());
        let adapter_limits = adapter.limits();
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter_limits.clone());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("lfo render"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Device {
            adapter: info.to_string(),
            message: e.to_string(),
        })?;
        let color_ok = adapter
            .get_texture_format_features(COLOR_FORMAT)
            .flags
            .sample_count_supported(4);
        let depth_ok = adapter
            .get_texture_format_features(DEPTH_FORMAT)
            .flags
            .sample_count_supported(4);
        let software = adapter.get_info().device_type == wgpu::DeviceType::Cpu;
        let wanted = options.samples.unwrap_or(if software { 1 } else { 4 });
        let samples = if wanted >= 4 && color_ok && depth_ok {
            4
        } else {
            1
        };

        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lfo shading"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lfo"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lfo"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu {
                adapter: info.to_string(),
                message: e.to_string(),
            });
        }
        let max_side = device.limits().max_texture_dimension_2d.min(MAX_SIDE);
        let mut renderer = Renderer {
            device,
            queue,
            adapter: info,
            pipeline,
            globals,
            bind_group,
            samples,
            max_side,
            targets: None,
            vertices: None,
            sphere: Arc::new(Mesh::sphere(1.0)),
            scratch: Vec::new(),
        };
        // Software rasterisers compile shaders at their first use: draw once now, so that
        // start-up carries that cost and not the first frame.
        let mut warm = DrawScene::empty();
        warm.add_marker("warm-up", DVec3::ZERO, 0.5, BACKGROUND);
        // Invariant: a fixed view, eye away from the target, with a positive field and size.
        #[allow(clippy::expect_used)]
        let camera = CameraModel::look_at(DVec3::new(0.0, -2.0, 0.0), DVec3::ZERO, 0.8, 16, 16)
            .expect("a valid view");
        renderer.render(&warm, &camera)?;
        Ok(renderer)
    }

    /// The adapter this renderer draws on.
    pub fn adapter(&self) -> &AdapterDescription {
        &self.adapter
    }

    /// Multisampling in use (1 or 4).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The largest image side this renderer accepts (px).
    pub fn max_side(&self) -> u32 {
        self.max_side
    }

    /// Checks an image size against the adapter.
    pub fn check_size(&self, width: u32, height: u32) -> Result<(), RenderError> {
        if width == 0 || height == 0 || width > self.max_side || height > self.max_side {
            return Err(RenderError::Size {
                width,
                height,
                max: self.max_side,
                adapter: self.adapter.to_string(),
            });
        }
        Ok(())
    }

    fn ensure_targets(&mut self, width: u32, height: u32) {
        let fits = self
            .targets
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height);
        if !fits {
            let size = wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            };
            let texture = |label, format, samples, usage| {
                self.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            };
            let resolved = texture(
                "frame",
                COLOR_FORMAT,
                1,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            );
            let multisampled = (self.samples > 1).then(|| {
                texture(
                    "frame (multisampled)",
                    COLOR_FORMAT,
                    self.samples,
                    wgpu::TextureUsages::RENDER_ATTACHMENT,
                )
                .create_view(&Default::default())
            });
            let depth = texture(
                "depth",
                DEPTH_FORMAT,
                self.samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default());
            let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
            let padded_row = (width * 4).div_ceil(align) * align;
            let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: padded_row as u64 * height as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.targets = Some(Targets {
                width,
                height,
                padded_row,
                multisampled,
                resolved_view: resolved.create_view(&Default::default()),
                resolved,
                depth,
                readback,
            });
        }
    }

    fn build_vertices(&mut self, scene: &DrawScene) {
        let mut out = std::mem::take(&mut self.scratch);
        out.clear();
        let mut push = |mesh: &Mesh, pose: &crate::geom::Iso3, scale: f64, color: [f32; 3]| {
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let local = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * scale;
                let w = *pose * local;
                let nw = pose.rotation * DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
                out.push(Vertex {
                    position: [w.x as f32, w.y as f32, w.z as f32],
                    normal: [nw.x as f32, nw.y as f32, nw.z as f32],
                    color,
                });
            }
        };
        for part in &scene.parts {
            let pose = scene.part_pose(part);
            push(&part.mesh, &pose, 1.0, linear(part.color));
        }
        let sphere = self.sphere.clone();
        for m in &scene.markers {
            let pose = crate::geom::Iso3::from_translation(m.centre);
            push(&sphere, &pose, m.radius, linear(m.color));
        }
        self.scratch = out;
    }

    /// Draws a frame as seen by `camera` (the image has the camera's size).
    pub fn render(
        &mut self,
        scene: &DrawScene,
        camera: &CameraModel,
    ) -> Result<RgbaImage, RenderError> {
        let (width, height) = (camera.width, camera.height);
        self.check_size(width, height)?;
        if !scene
            .bodies
            .iter()
            .all(|b| b.pose.translation.is_finite() && b.pose.rotation.is_finite())
            || !scene
                .markers
                .iter()
                .all(|m| m.centre.is_finite() && m.radius.is_finite())
        {
            return Err(RenderError::NonFinite);
        }
        self.build_vertices(scene);
        let scope_oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);

        let bytes: &[u8] = bytemuck::cast_slice(&self.scratch);
        let count = self.scratch.len() as u32;
        let need = (bytes.len() as u64).max(4);
        let vbuf = match &self.vertices {
            Some((buffer, cap)) if *cap >= need => buffer.clone(),
            _ => {
                let cap = need.next_power_of_two();
                let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("vertices"),
                    size: cap,
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                self.vertices = Some((buffer.clone(), cap));
                buffer
            }
        };
        if !bytes.is_empty() {
            self.queue.write_buffer(&vbuf, 0, bytes);
        }
        let vp = camera.view_projection().to_cols_array_2d();
        let eye = camera.eye();
        let light = DVec3::from_array(LIGHT_DIRECTION).normalize();
        let globals = Globals {
            view_proj: vp.map(|c| c.map(|v| v as f32)),
            eye: [eye.x as f32, eye.y as f32, eye.z as f32, 1.0],
            light: [light.x as f32, light.y as f32, light.z as f32, AMBIENT],
        };
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));

        let pipeline = self.pipeline.clone();
        let bind_group = self.bind_group.clone();
        let device = self.device.clone();
        let queue = self.queue.clone();
        self.ensure_targets(width, height);
        // Invariant: ensure_targets has just made the targets when there were none.
        #[allow(clippy::expect_used)]
        let t = self.targets.as_ref().expect("just made");
        let bg = linear(BACKGROUND);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        {
            let (view, resolve) = match &t.multisampled {
                Some(ms) => (ms, Some(&t.resolved_view)),
                None => (&t.resolved_view, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: bg[0] as f64,
                            g: bg[1] as f64,
                            b: bg[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth,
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
            if count > 0 {
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.set_vertex_buffer(0, vbuf.slice(..));
                pass.draw(0..count, 0..1);
            }
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &t.resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &t.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(t.padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let slice = t.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let gpu_error = |message: String| RenderError::Gpu {
            adapter: self.adapter.to_string(),
            message,
        };
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| gpu_error(e.to_string()))?;
        let mapped = rx
            .recv()
            .map_err(|e| gpu_error(e.to_string()))?
            .map_err(|e| gpu_error(e.to_string()));
        let mut pixels = Vec::with_capacity(width as usize * height as usize * 4);
        if mapped.is_ok() {
            let data = slice
                .get_mapped_range()
                .map_err(|e| gpu_error(e.to_string()))?;
            for row in data.chunks(t.padded_row as usize).take(height as usize) {
                pixels.extend_from_slice(&row[..width as usize * 4]);
            }
            drop(data);
            t.readback.unmap();
        }
        let validation = pollster::block_on(scope.pop());
        let oom = pollster::block_on(scope_oom.pop());
        if let Some(e) = validation.or(oom) {
            return Err(gpu_error(e.to_string()));
        }
        mapped?;
        RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| gpu_error("the read-back frame has the wrong size".into()))
    }
}

/// A solid colour's shade range: whether an sRGB pixel is this colour lit somewhere between
/// the ambient share and full light (channel ratios kept within `tolerance`).
pub fn is_shade_of(pixel: [u8; 3], color: Rgb, tolerance: f32) -> bool {
    let p = pixel.map(srgb_to_linear);
    let c = linear(color);
    let k = (p[0] + p[1] + p[2]) / (c[0] + c[1] + c[2]).max(1e-6);
    if !(AMBIENT * 0.9..=1.05).contains(&k) {
        return false;
    }
    (0..3).all(|i| (p[i] - c[i] * k).abs() <= tolerance * c[i].max(0.05))
}
