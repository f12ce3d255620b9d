//! The scene file format, version 1: what researchers write in `assets/scenes/*.ron`.
//!
//! Units: metres, seconds, kilograms, degrees for angles in files (radians in code). Axes:
//! right-handed, **+Z up**, the floor is the plane z = 0. Colours are sRGB triples in [0, 1]
//! as a colour picker shows them. Every struct rejects unknown fields, so a misspelt field
//! name is an error, not a silently ignored line. The README's "Scene file reference" lists
//! every field with its unit and default; keep the two in step.

use serde::{Deserialize, Serialize};

/// The version this program reads. Bump it when a change would make old files mean something else.
pub const SCENE_FORMAT_VERSION: u32 = 1;

pub type Vec2f = (f32, f32);
pub type Vec3f = (f32, f32, f32);
pub type Colour = (f32, f32, f32);

/// A whole scene.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Scene")]
pub struct SceneFile {
    /// Must equal [`SCENE_FORMAT_VERSION`].
    pub version: u32,
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub floor: FloorSpec,
    pub tables: Vec<TableSpec>,
    pub areas: Vec<AreaSpec>,
    /// The kinds of item (e.g. hex keys), with the words used when the robot speaks of them.
    pub kinds: Vec<KindSpec>,
    pub items: Vec<ItemSpec>,
    pub kits: Vec<KitSpec>,
    pub robot: RobotSpec,
    pub human: HumanSpec,
    pub cameras: Vec<CameraSpec>,
    #[serde(default)]
    pub lights: LightsSpec,
    #[serde(default)]
    pub timing: TimingSpec,
    /// How the simulated human behaves (the human part of the transition function T) and
    /// how the robot reads its proxemics and gaze.
    #[serde(default)]
    pub human_model: HumanModelSpec,
    /// The dialogue file (sentences per speech act, words per kind), relative to the scene
    /// file's folder; default: the built-in English `assets/dialogue/en.ron`.
    #[serde(default)]
    pub dialogue: Option<String>,
    /// Text drawn in the videos: area names, item names.
    #[serde(default)]
    pub labels: LabelsSpec,
    /// A second view shown in a corner of the main camera's video.
    #[serde(default)]
    pub inset: Option<InsetSpec>,
}

/// Which labels the videos show (previews always show area labels).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LabelsSpec {
    /// Each area's `label` in front of it.
    #[serde(default = "yes")]
    pub areas: bool,
    /// Each item's kind name beside it.
    #[serde(default)]
    pub items: bool,
}
impl Default for LabelsSpec {
    fn default() -> Self {
        LabelsSpec {
            areas: true,
            items: false,
        }
    }
}
fn yes() -> bool {
    true
}

/// Picture in picture: another camera's view (e.g. a close-up of the shared table) drawn in a
/// corner of the main video.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InsetSpec {
    /// The id of a camera in `cameras`.
    pub camera: String,
    /// Which corner.
    #[serde(default)]
    pub corner: Corner,
    /// Width of the inset as a fraction of the video's width (0.15..=0.5).
    #[serde(default = "default_inset_width")]
    pub width: f32,
}
fn default_inset_width() -> f32 {
    0.3
}

/// A corner of the frame.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum Corner {
    TopLeft,
    #[default]
    TopRight,
    BottomLeft,
    BottomRight,
}

/// An espeak-ng voice: who sounds how.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[serde(deny_unknown_fields)]
pub struct VoiceSpec {
    /// espeak-ng voice and variant, e.g. "en-us+m3" (`espeak-ng --voices` lists them).
    pub name: String,
    /// Speaking rate, words per minute (80..=450).
    #[serde(default = "default_rate")]
    pub rate_wpm: u32,
    /// Pitch, 0..=99 (espeak-ng's default is 50).
    #[serde(default = "default_pitch")]
    pub pitch: u32,
}
fn default_rate() -> u32 {
    160
}
fn default_pitch() -> u32 {
    50
}
pub fn default_robot_voice() -> VoiceSpec {
    VoiceSpec {
        name: "en-us+m3".into(),
        rate_wpm: 150,
        pitch: 35,
    }
}
pub fn default_human_voice() -> VoiceSpec {
    // The default avatar is short-haired; a male voice matches it (issue 15).
    VoiceSpec {
        name: "en-us+m1".into(),
        rate_wpm: 165,
        pitch: 55,
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FloorSpec {
    /// Extent along x and y, metres, centred on the origin.
    #[serde(default = "default_floor_size")]
    pub size: Vec2f,
    #[serde(default = "default_floor_colour")]
    pub colour: Colour,
}

impl Default for FloorSpec {
    fn default() -> Self {
        Self {
            size: default_floor_size(),
            colour: default_floor_colour(),
        }
    }
}
fn default_floor_size() -> Vec2f {
    (8.0, 8.0)
}
fn default_floor_colour() -> Colour {
    (0.55, 0.56, 0.58)
}

/// A table: a top slab on four legs. Its top surface is at z = `size.2`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    pub id: String,
    /// Centre of the table on the floor (x, y), metres.
    pub centre: Vec2f,
    /// Rotation about +Z, degrees.
    #[serde(default)]
    pub yaw_deg: f32,
    /// Length along the table's x, depth along its y, height of the top surface; metres.
    pub size: Vec3f,
    #[serde(default = "default_table_colour")]
    pub colour: Colour,
}
fn default_table_colour() -> Colour {
    (0.62, 0.47, 0.32)
}

/// Who an area belongs to.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Owner {
    Robot,
    Human,
    Shared,
}

/// What an area is for.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    /// Items lying here are accessible to the owner (and to both agents when shared).
    Resource,
    /// The owner's kit: items placed here count towards the owner's kit.
    Kit,
}

/// The two agents.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Agent {
    Robot,
    Human,
}

/// A rectangular area (a mat) on a table.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AreaSpec {
    pub id: String,
    pub table: String,
    pub owner: Owner,
    pub role: Role,
    /// Centre relative to the table's centre, in the table's frame (x, y), metres.
    pub centre: Vec2f,
    /// Extent along the table's x and y, metres.
    pub size: Vec2f,
    /// Text drawn on the mat in previews and the researcher overlay; empty for none.
    #[serde(default)]
    pub label: String,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KindSpec {
    pub id: String,
    /// Singular words for speech, e.g. "hex key".
    pub name: String,
    /// Plural words, e.g. "hex keys"; default: `name` + "s".
    #[serde(default)]
    pub plural: String,
    /// A glTF 2.0 file (`.glb`, or `.gltf` with its `.bin`) drawn for items of this kind,
    /// relative to the scene file's folder, e.g. "../meshes/wrench.glb". Its size is the
    /// item's size: items of a kind with a mesh may leave out `shape` (the collision shape is
    /// then the mesh's bounding box).
    #[serde(default)]
    pub mesh: Option<String>,
}

/// Shape of an item, sizes in metres.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ShapeSpec {
    /// A box; `size` = (x, y, z), z is its height as it lies.
    Box {
        size: Vec3f,
    },
    /// An upright cylinder (axis along +Z).
    Cylinder {
        radius: f32,
        height: f32,
    },
    Sphere {
        radius: f32,
    },
    /// A capsule lying along its x axis; `length` is the whole length, caps included.
    Capsule {
        radius: f32,
        length: f32,
    },
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ItemSpec {
    pub id: String,
    pub kind: String,
    /// The collision shape (and, for kinds without a mesh, what is drawn). Default for a kind
    /// with a mesh: a box the size of the mesh. After loading, every item of a [`Scene`] has
    /// one (the loader fills it in); read it with [`ItemSpec::shape`].
    ///
    /// [`Scene`]: super::Scene
    #[serde(default)]
    pub shape: Option<ShapeSpec>,
    /// Kilograms.
    pub mass: f32,
    /// sRGB colour of a primitive item (default light grey), or a tint multiplying a mesh's
    /// own colours (default none).
    #[serde(default)]
    pub colour: Option<Colour>,
    /// The area it starts in (resting on that area's table).
    pub area: String,
    /// Position relative to the area's centre, in the table's frame (x, y), metres.
    #[serde(default)]
    pub at: Vec2f,
    /// Rotation about +Z relative to the table, degrees.
    #[serde(default)]
    pub yaw_deg: f32,
}

impl ItemSpec {
    /// The collision shape. Every item of a loaded [`super::Scene`] has one; an item that has
    /// none (a file not yet loaded) reads as a 5 cm cube.
    pub fn shape(&self) -> ShapeSpec {
        self.shape.unwrap_or(ShapeSpec::Box {
            size: (0.05, 0.05, 0.05),
        })
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KitNeed {
    pub kind: String,
    #[serde(default = "one")]
    pub count: u32,
}
fn one() -> u32 {
    1
}

/// What an agent's kit needs (the paper's K_i) and where the kit is assembled.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KitSpec {
    pub agent: Agent,
    /// A `Kit` area owned by `agent`.
    pub area: String,
    pub needs: Vec<KitNeed>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// URDF file, relative to the scene file's folder.
    pub urdf: String,
    /// Position of the URDF root (x, y, z), metres; usually on a table top.
    pub base: Vec3f,
    /// Rotation of the base about +Z, degrees.
    #[serde(default)]
    pub yaw_deg: f32,
    /// The link whose origin is the point between the fingertips.
    pub tool_link: String,
    /// The prismatic finger joints (opening = +value on each).
    pub finger_joints: Vec<String>,
    /// Joint values of the rest pose by joint name (radians or metres); joints not named are 0.
    /// Also the seed of the inverse kinematics, so give it a tool-down "ready" posture.
    #[serde(default)]
    pub home: std::collections::BTreeMap<String, f32>,
    /// Speed limit of every arm joint, rad/s (the URDF's own limit applies if lower).
    #[serde(default = "default_joint_speed")]
    pub joint_speed: f32,
    /// Acceleration limit of every arm joint, rad/s².
    #[serde(default = "default_joint_accel")]
    pub joint_accel: f32,
    /// Speed of the tool along straight segments, m/s.
    #[serde(default = "default_tool_speed")]
    pub tool_speed: f32,
    /// Height above a table top at which the tool travels between grasps, metres.
    #[serde(default = "default_approach_height")]
    pub approach_height: f32,
    /// Finger opening speed, m/s per finger.
    #[serde(default = "default_finger_speed")]
    pub finger_speed: f32,
    #[serde(default = "default_robot_colour")]
    pub colour: Colour,
    #[serde(default = "default_robot_voice")]
    pub voice: VoiceSpec,
}
fn default_joint_speed() -> f32 {
    1.2
}
fn default_joint_accel() -> f32 {
    3.0
}
fn default_tool_speed() -> f32 {
    0.35
}
fn default_approach_height() -> f32 {
    0.18
}
fn default_finger_speed() -> f32 {
    0.08
}
fn default_robot_colour() -> Colour {
    (0.82, 0.84, 0.88)
}

/// A place where the human stands to work.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WorkPositionSpec {
    pub id: String,
    /// Floor position (x, y), metres.
    pub at: Vec2f,
    /// Direction the body faces, degrees about +Z (0 = +X, 90 = +Y).
    pub facing_deg: f32,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeadSpec {
    /// Height of the eyes above the floor, metres.
    #[serde(default = "default_eye_height")]
    pub eye_height: f32,
    /// How fast the head turns towards a gaze target, degrees per second.
    #[serde(default = "default_gaze_speed")]
    pub turn_speed_deg: f32,
    /// Largest head yaw relative to the torso, degrees; beyond it the body turns too.
    #[serde(default = "default_head_yaw")]
    pub max_yaw_deg: f32,
}
impl Default for HeadSpec {
    fn default() -> Self {
        Self {
            eye_height: default_eye_height(),
            turn_speed_deg: default_gaze_speed(),
            max_yaw_deg: default_head_yaw(),
        }
    }
}
fn default_eye_height() -> f32 {
    1.62
}
fn default_gaze_speed() -> f32 {
    150.0
}
fn default_head_yaw() -> f32 {
    75.0
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HumanSpec {
    /// The work position it starts at.
    pub start: String,
    pub work_positions: Vec<WorkPositionSpec>,
    /// Walking speed, m/s.
    #[serde(default = "default_walk_speed")]
    pub walk_speed: f32,
    /// Body turning speed, degrees per second.
    #[serde(default = "default_turn_speed")]
    pub turn_speed_deg: f32,
    /// Farthest a hand reaches from the shoulder, metres.
    #[serde(default = "default_reach")]
    pub reach: f32,
    /// Hand speed when reaching, m/s.
    #[serde(default = "default_hand_speed")]
    pub hand_speed: f32,
    /// Height of the shoulders above the floor, metres.
    #[serde(default = "default_shoulder_height")]
    pub shoulder_height: f32,
    #[serde(default)]
    pub head: HeadSpec,
    #[serde(default = "default_shirt")]
    pub shirt_colour: Colour,
    #[serde(default = "default_skin")]
    pub skin_colour: Colour,
    #[serde(default = "default_human_voice")]
    pub voice: VoiceSpec,
}
fn default_walk_speed() -> f32 {
    0.8
}
fn default_turn_speed() -> f32 {
    120.0
}
fn default_reach() -> f32 {
    0.62
}
fn default_hand_speed() -> f32 {
    0.5
}
fn default_shoulder_height() -> f32 {
    1.42
}
fn default_shirt() -> Colour {
    (0.20, 0.45, 0.75)
}
fn default_skin() -> Colour {
    (0.87, 0.68, 0.55)
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    pub id: String,
    /// Eye position (x, y, z), metres.
    pub position: Vec3f,
    /// The point the camera looks at, metres.
    pub look_at: Vec3f,
    /// Vertical field of view, degrees.
    #[serde(default = "default_fov")]
    pub fov_deg: f32,
    /// Width and height in pixels; both must be even (H.264 with yuv420p needs it).
    #[serde(default = "default_resolution")]
    pub resolution: (u32, u32),
    /// Frames per second of videos from this camera.
    #[serde(default = "default_fps")]
    pub fps: u32,
}
fn default_fov() -> f32 {
    45.0
}
fn default_resolution() -> (u32, u32) {
    (1280, 720)
}
fn default_fps() -> u32 {
    30
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LightsSpec {
    /// Direction the key (sun) light travels, need not be unit length.
    #[serde(default = "default_key_direction")]
    pub key_direction: Vec3f,
    /// Key light colour (sRGB) times intensity.
    #[serde(default = "default_key_colour")]
    pub key_colour: Colour,
    #[serde(default = "default_key_intensity")]
    pub key_intensity: f32,
    /// Ambient fill (sRGB).
    #[serde(default = "default_ambient")]
    pub ambient: Colour,
    /// Background colour (sRGB).
    #[serde(default = "default_sky")]
    pub background: Colour,
}
impl Default for LightsSpec {
    fn default() -> Self {
        Self {
            key_direction: default_key_direction(),
            key_colour: default_key_colour(),
            key_intensity: default_key_intensity(),
            ambient: default_ambient(),
            background: default_sky(),
        }
    }
}
fn default_key_direction() -> Vec3f {
    (0.45, 0.6, -1.0)
}
fn default_key_colour() -> Colour {
    (1.0, 0.97, 0.92)
}
fn default_key_intensity() -> f32 {
    2.6
}
fn default_ambient() -> Colour {
    (0.42, 0.45, 0.5)
}
fn default_sky() -> Colour {
    (0.86, 0.89, 0.93)
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimingSpec {
    /// Physics steps per second (fixed step = 1 / physics_hz).
    #[serde(default = "default_physics_hz")]
    pub physics_hz: u32,
    /// Seconds between the robot's decisions.
    #[serde(default = "default_decision_period")]
    pub decision_period_s: f32,
    /// Longest episode, seconds.
    #[serde(default = "default_max_episode")]
    pub max_episode_s: f32,
}
impl Default for TimingSpec {
    fn default() -> Self {
        Self {
            physics_hz: default_physics_hz(),
            decision_period_s: default_decision_period(),
            max_episode_s: default_max_episode(),
        }
    }
}
fn default_physics_hz() -> u32 {
    120
}
fn default_decision_period() -> f32 {
    1.0
}
fn default_max_episode() -> f32 {
    90.0
}

/// The stochastic human behaviour model and the need-inference curves (seed paper V-B.5).
///
/// The same parameters drive the planner's prediction and the simulated human in the world,
/// so what the planner predicts is what the world does.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HumanModelSpec {
    /// Chance per step that a human who lacks an item it cannot get asks the robot about it.
    #[serde(default = "default_p_ask")]
    pub p_ask: f32,
    /// Chance that the human accepts an item the robot offers.
    #[serde(default = "default_p_accept")]
    pub p_accept_offer: f32,
    /// Chance per step that a human whose question went unanswered takes a shared item anyway.
    #[serde(default = "default_p_take_unanswered")]
    pub p_take_unanswered: f32,
    /// Chance per step that a human with nothing to do looks at the robot's resource area.
    #[serde(default = "default_p_look")]
    pub p_look_when_seeking: f32,
    /// Chance per step that a human lacking a kind it sees among the robot's parts (and can
    /// get nowhere else) asks the robot to spare one, after a look at them.
    #[serde(default = "default_p_plead")]
    pub p_plead: f32,
    /// How many times a human seeking a kind it cannot get looks for it before it says it
    /// will manage without and goes back to its bench (it comes back for one that appears
    /// in the shared area).
    #[serde(default = "default_looks_before_giving_up")]
    pub looks_before_giving_up: u32,
    /// Proxemics: distance (m) from the human to the shared or robot resource area at which
    /// P(need | L_h) is one half, and the width of the logistic curve (m).
    #[serde(default = "default_need_distance")]
    pub need_distance_m: f32,
    #[serde(default = "default_need_distance_scale")]
    pub need_distance_scale_m: f32,
    /// Gaze: angular width (deg) of P(need | G_h), a Gaussian in the angle between the gaze
    /// and the direction to the shared area, the robot's kit or its resource area.
    #[serde(default = "default_gaze_sigma")]
    pub gaze_sigma_deg: f32,
    /// Floor of both curves, so no single observation rules a need out.
    #[serde(default = "default_need_floor")]
    pub need_floor: f32,
    /// The robot's prior: the chance that the human's kit needs any given kind.
    #[serde(default = "default_prior_need")]
    pub prior_need_probability: f32,
}
impl Default for HumanModelSpec {
    fn default() -> Self {
        Self {
            p_ask: default_p_ask(),
            p_accept_offer: default_p_accept(),
            p_take_unanswered: default_p_take_unanswered(),
            p_look_when_seeking: default_p_look(),
            looks_before_giving_up: default_looks_before_giving_up(),
            p_plead: default_p_plead(),
            need_distance_m: default_need_distance(),
            need_distance_scale_m: default_need_distance_scale(),
            gaze_sigma_deg: default_gaze_sigma(),
            need_floor: default_need_floor(),
            prior_need_probability: default_prior_need(),
        }
    }
}
fn default_p_ask() -> f32 {
    0.7
}
fn default_p_accept() -> f32 {
    0.95
}
fn default_p_take_unanswered() -> f32 {
    0.5
}
fn default_p_plead() -> f32 {
    1.0
}
fn default_looks_before_giving_up() -> u32 {
    6
}
fn default_p_look() -> f32 {
    0.8
}
fn default_need_distance() -> f32 {
    0.9
}
fn default_need_distance_scale() -> f32 {
    0.15
}
fn default_gaze_sigma() -> f32 {
    25.0
}
fn default_prior_need() -> f32 {
    0.35
}
fn default_need_floor() -> f32 {
    0.1
}
