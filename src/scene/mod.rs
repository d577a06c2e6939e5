//! The scene model: what a parsed and validated scene file describes.
//!
//! Every value here has been checked by [`parse`]: lengths are positive and finite, normals are
//! unit vectors, counts are within their limits. Code downstream (the CPU evaluator, codegen)
//! can rely on that and never re-validates.

pub(crate) mod error;
mod extent;
pub(crate) mod options;
mod overrides;
mod parse;
mod values;

use glam::{DMat3, DVec3};

pub use error::{SceneError, vector};
pub use extent::LocalBox;
pub use overrides::{AoOverrides, ChordCount, RayCount};
pub use parse::{
    BakeProgress, MAX_CHORDS, MAX_IMAGE_SIDE, MAX_NESTING, MAX_RAYS, MAX_SAMPLES, MIN_CHORDS,
    NoProgress, ValidateOnly, parse, parse_with_assets, parse_with_progress,
};
pub use values::{
    Direction, Extent3, Length, MAX_MAGNITUDE, MIN_LENGTH, SampleCount, check_target_error,
};

use crate::scene::options::{AoMethod, Axis, Membership, Normalization};

/// Albedo of objects that set none.
pub const DEFAULT_ALBEDO: [f32; 3] = [0.8, 0.8, 0.8];

/// A validated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub camera: Camera,
    pub image: ImageSize,
    pub ao: AoSettings,
    pub lighting: Lighting,
    /// Top-level objects, unioned.
    pub objects: Vec<Object>,
    /// Where the file wrote its `[ao]` settings, for refusals after parsing.
    pub origin: Origin,
}

/// Where a parsed scene wrote each `[ao]` key, as a location in its file, so that a refusal
/// made after parsing (a setting the GPU cannot render) names the line, as the parser's own
/// errors do. Locations never make two scenes differ: equal settings written on other lines
/// are the same scene.
#[derive(Clone, Default)]
pub struct Origin {
    places: std::collections::BTreeMap<String, SceneError>,
}

impl PartialEq for Origin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Where the file wrote one entity (an object: its `type`), for a refusal after parsing that
/// concerns it (its height map too large for the GPU). Like [`Origin`], it never makes two
/// entities differ; an entity made in code has none.
#[derive(Clone, Default)]
pub struct Place(Option<Box<SceneError>>);

impl PartialEq for Place {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Opaque, like the comparison: a scene's debug text (the sweep's cache key of a reference)
/// does not change when its file only moves lines.
impl std::fmt::Debug for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Place")
    }
}

impl std::fmt::Debug for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Origin")
    }
}

impl Place {
    /// The location of `at`, whose message is dropped.
    pub fn at(at: SceneError) -> Self {
        Self(Some(Box::new(at)))
    }

    /// `message` at this place: `file:line:col: message`, the line and its caret.
    pub fn locate(&self, message: impl Into<String>) -> Option<SceneError> {
        self.0.as_ref().map(|p| SceneError {
            message: message.into(),
            ..(**p).clone()
        })
    }
}

impl Origin {
    /// Records `key` (as `ao.chords`) at the location of `place`, whose message is dropped.
    pub fn record(&mut self, key: String, place: SceneError) {
        self.places.insert(key, place);
    }

    /// `message` located where the file wrote `key`; None for a key the file did not write.
    pub fn locate(&self, key: &str, message: impl Into<String>) -> Option<SceneError> {
        self.places.get(key).map(|p| SceneError {
            message: message.into(),
            ..p.clone()
        })
    }
}

/// A pinhole camera. `position != look_at`, and `up` is not parallel to the view direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub position: DVec3,
    pub look_at: DVec3,
    pub up: Direction,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y: f64,
}

impl Camera {
    /// Orthonormal camera frame: (right, up, forward).
    pub fn frame(&self) -> (DVec3, DVec3, DVec3) {
        let forward = (self.look_at - self.position).normalize();
        let right = forward.cross(self.up.get()).normalize();
        let up = right.cross(forward);
        (right, up, forward)
    }

    /// The scene's length scale for step and epsilon policies: the framing distance.
    pub fn scale(&self) -> f64 {
        (self.look_at - self.position).length()
    }
}

/// Output image size, each side in `1..=MAX_IMAGE_SIDE`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageSize {
    width: u32,
    height: u32,
}

impl ImageSize {
    /// A size from user input (a CLI flag), with the same limits as the scene file.
    pub fn new(width: u32, height: u32) -> Result<Self, String> {
        for (name, v) in [("width", width), ("height", height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(format!(
                    "image {name} {v} is out of range: it must be in 1..={MAX_IMAGE_SIDE}"
                ));
            }
        }
        Ok(Self { width, height })
    }

    pub fn width(self) -> u32 {
        self.width
    }

    pub fn height(self) -> u32 {
        self.height
    }
}

/// The `[ao]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct AoSettings {
    pub method: AoMethod,
    /// The neighbourhood radius R, in scene units.
    pub radius: Length,
    /// n, the sample count of the volumetric and containment estimators.
    pub samples: SampleCount,
    /// μ for the containment test and the ray-traced reference.
    pub membership: Membership,
    pub normalization: Normalization,
    pub axis: Axis,
    /// How each pixel's sample set is turned and shifted; `None`: the method's default
    /// ([`AoSettings::decorrelation`]).
    pub decorrelation: Option<crate::scene::options::Decorrelation>,
    /// The filter of the AO term before shading; `None`: the method's default
    /// ([`AoSettings::denoise`]).
    pub denoise: Option<crate::scene::options::Denoise>,
    /// Frames averaged, each with the next frame index, `1..=MAX_ACCUMULATE` (1: none).
    pub accumulate: u32,
    /// The frame index that advances the per-pixel pattern; set by the renderer (accumulation,
    /// the viewer), not a scene key.
    pub frame_index: u32,
    /// Rays per point of the ray-traced reference.
    pub rays: u32,
    /// Chords per side of the exact reference's polar grid (chords² chords in all).
    pub chords: u32,
    /// Seed of the sample set.
    pub seed: u64,
    /// Newton steps refining each pipe's Taylor z*, in `0..=MAX_NEWTON_STEPS`.
    pub newton_steps: u32,
    pub derivative: crate::scene::options::Derivative,
    /// The disk points; `None`: the pattern's default ([`AoSettings::sample_set`]).
    pub sample_set: Option<crate::scene::options::SampleSetKind>,
    /// The volumetric estimator's self-occlusion factor for displaced objects: the rest of the
    /// scene sees their base surface and their relief is a height field in tangent space.
    /// `false` steps the displaced surface by Taylor like any other.
    pub relief_occlusion: bool,
    /// Which part of each pipe's chord counts as open.
    pub free_length: crate::scene::options::FreeLength,
    /// How each pipe's free part is found.
    pub pipe_model: crate::scene::options::PipeModel,
    /// The model's budget (segments, subdivision depth or evaluations); `None`: its default.
    pub pipe_steps: Option<u32>,
    /// The target-error mode: the volumetric estimator takes pipes a batch at a time, `samples`
    /// at most, until its error estimate is at most this, in (0, 1).
    pub target_error: Option<f64>,
    /// Render the share of the pipes the target-error mode took instead of the AO (`render
    /// --debug n-map`); not a scene key.
    pub debug_pipes: bool,
}

impl AoSettings {
    /// How each pixel's samples are turned and shifted: the pattern asked for, else the
    /// per-pixel one, but for Crytek's SSAO, whose definition is the 4×4 tile of rotations (and
    /// its blur).
    pub fn decorrelation(&self) -> crate::scene::options::Decorrelation {
        use crate::scene::options::Decorrelation;
        self.decorrelation.unwrap_or(match self.method {
            AoMethod::Crytek => Decorrelation::Tile4,
            _ => Decorrelation::PerPixel,
        })
    }

    /// The filter the AO term takes: the one asked for, else `edge_aware` for a sampled method
    /// (Crytek's SSAO: the 4×4 box of its definition) and none for a deterministic one (`exact`
    /// is a reference, the normal march has no noise).
    pub fn denoise(&self) -> crate::scene::options::Denoise {
        use crate::scene::options::Denoise;
        self.denoise.unwrap_or(match self.method {
            AoMethod::Crytek => Denoise::Box4,
            m if m.is_sampled() => Denoise::EdgeAware,
            _ => Denoise::None,
        })
    }

    /// The disk points the pipes and points pass through: the one asked for, else the
    /// Fibonacci spiral under the per-pixel pattern (its rings are the pattern's strata, and
    /// it measured best there, docs/pictures.md) and the Poisson disk otherwise (best for one
    /// set, docs/speed-accuracy.md).
    pub fn sample_set(&self) -> crate::scene::options::SampleSetKind {
        use crate::scene::options::{Decorrelation, SampleSetKind};
        self.sample_set.unwrap_or(match self.decorrelation() {
            Decorrelation::PerPixel => SampleSetKind::Spiral,
            _ => SampleSetKind::Poisson,
        })
    }

    /// Why `accumulate` cannot be taken with these settings, if it cannot: frames of a
    /// deterministic method, or of a pattern that the frame index does not advance, are all alike.
    pub fn check_accumulate(&self) -> Result<(), String> {
        use crate::scene::options::{Decorrelation, MAX_ACCUMULATE};
        let k = self.accumulate;
        if !(1..=MAX_ACCUMULATE).contains(&k) {
            return Err(format!(
                "accumulate = {k} is out of range: it must be in 1..={MAX_ACCUMULATE} frames"
            ));
        }
        if k == 1 {
            return Ok(());
        }
        if !self.method.is_sampled() {
            return Err(format!(
                "accumulate = {k} asks for frames of method = \"{}\", which has no samples to vary: every frame would be the same",
                self.method
            ));
        }
        if self.decorrelation() != Decorrelation::PerPixel {
            return Err(format!(
                "accumulate = {k} needs decorrelation = \"per_pixel\": with \"{}\" every frame takes the same samples",
                self.decorrelation()
            ));
        }
        Ok(())
    }

    /// `pipe_steps` for the chosen model: the value given, or the model's default, within the
    /// model's range (the parser and the flags refuse others with `check_pipe_steps`; this
    /// keeps a value set in code from reaching a renderer out of range).
    pub fn pipe_steps(&self) -> u32 {
        let (lo, hi, default) = self.pipe_model.steps_range();
        self.pipe_steps.unwrap_or(default).clamp(lo, hi)
    }

    /// Switches the pipe model; a budget set for another model is dropped for the new one's
    /// default (the flags, the regress manifests, the viewer and the sweep switch this way).
    pub fn set_pipe_model(&mut self, model: crate::scene::options::PipeModel) {
        if model != self.pipe_model {
            self.pipe_steps = None;
        }
        self.pipe_model = model;
    }

    /// Why `pipe_steps` does not suit the chosen model, if it does not.
    pub fn check_pipe_steps(&self) -> Result<(), String> {
        let (lo, hi, _) = self.pipe_model.steps_range();
        match self.pipe_steps {
            Some(k) if self.pipe_model == crate::scene::options::PipeModel::Taylor => Err(format!(
                "pipe_steps = {k} has no meaning for pipe_model = \"taylor\" (its knob is newton_steps)"
            )),
            Some(k) if !(lo..=hi).contains(&k) => Err(format!(
                "pipe_steps = {k} is out of range for pipe_model = \"{}\": it must be in {lo}..={hi}",
                self.pipe_model
            )),
            _ => Ok(()),
        }
    }
}

impl Default for AoSettings {
    fn default() -> Self {
        Self {
            method: AoMethod::Volumetric,
            radius: Length::ONE,
            samples: SampleCount::DEFAULT,
            membership: Membership::Cubic,
            normalization: Normalization::Wis,
            axis: Axis::Normal,
            decorrelation: None,
            denoise: None,
            accumulate: 1,
            frame_index: 0,
            rays: 256,
            chords: 64,
            seed: 1,
            newton_steps: 0,
            derivative: crate::scene::options::Derivative::Analytic,
            sample_set: None,
            relief_occlusion: true,
            free_length: crate::scene::options::FreeLength::FirstHit,
            pipe_model: crate::scene::options::PipeModel::Refined,
            pipe_steps: None,
            target_error: None,
            debug_pipes: false,
        }
    }
}

/// Sky radiance and an optional sun.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    pub sky: [f32; 3],
    pub sun: Option<Sun>,
    /// An environment map: it replaces the uniform sky as the sky radiance, and the diffuse
    /// light becomes albedo × irradiance(N) × AO.
    pub environment: Option<crate::environment::Environment>,
    /// Light by the irradiance in the estimator's bent normal (the average open direction)
    /// instead of the surface normal. Needs an environment.
    pub bent_normal: bool,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            sky: [1.0, 1.0, 1.0],
            sun: None,
            environment: None,
            bent_normal: false,
        }
    }
}

/// A named lighting for scenes that do not set their own (`[lighting] preset`): a key light
/// (the sun, placed relative to the camera) and a fill (the sky). A `sky` or `sun` the file
/// also gives replaces the preset's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightingPreset {
    /// A photographer's three-quarter key: a soft sun (6° across) from above the camera's left
    /// shoulder, 40° up and 45° round from the view, warm, with a cool, dimmer sky as the fill.
    Studio,
}

impl LightingPreset {
    pub const ALL: [Self; 1] = [Self::Studio];
    pub const NAMES: [&'static str; 1] = ["studio"];

    /// The key light for `camera`: towards it is 45° left of the view's reverse and 40° up
    /// from the camera's horizontal plane.
    pub fn key(self, camera: &Camera) -> Sun {
        let (right, up, forward) = camera.frame();
        let (yaw, pitch) = (45f64.to_radians(), 40f64.to_radians());
        let across = -forward * yaw.cos() - right * yaw.sin();
        let towards = (across * pitch.cos() + up * pitch.sin()).normalize();
        Sun {
            direction: Direction::new(towards).unwrap_or(Direction::Y),
            color: [0.95, 0.88, 0.76],
            angle: 6.0,
        }
    }

    /// The fill: the sky's radiance.
    pub fn fill(self) -> [f32; 3] {
        [0.42, 0.45, 0.52]
    }
}

/// A directional light: a disk of angular diameter `angle` in the sky.
#[derive(Clone, Debug, PartialEq)]
pub struct Sun {
    /// Towards the sun.
    pub direction: Direction,
    pub color: [f32; 3],
    /// The disk's angular diameter in degrees, in `[0, MAX_SUN_ANGLE]`; 0 for a point and
    /// hard shadows.
    pub angle: f64,
}

/// The largest `sun.angle`, in degrees: wider, the closest-approach penumbra is no longer an
/// estimate of a small disk.
pub const MAX_SUN_ANGLE: f64 = 20.0;

impl Sun {
    /// tan of the disk's angular radius, the penumbra's width per unit of distance; 0 for
    /// hard shadows.
    pub fn tan_radius(&self) -> f64 {
        (0.5 * self.angle).to_radians().tan()
    }
}

/// One node of the scene tree: a shape, where it is, and what modifies its distance.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub shape: Shape,
    pub transform: Transform,
    pub repeat: Option<Repeat>,
    /// Subtracted from the local distance: inflates and rounds the shape.
    pub round: Option<Length>,
    /// Hollows the shape into a wall around its surface, `|d| - t`: the wall is 2t thick.
    pub shell: Option<Length>,
    /// A height map raising the surface along its normal, last of the distance modifiers.
    pub displace: Option<Displace>,
    /// Motion over time; `transform` is the pose at time 0 (see [`Scene::at_time`]).
    pub animation: Option<Animation>,
    pub albedo: Option<[f32; 3]>,
    /// Where the file wrote it.
    pub place: Place,
}

/// An object's motion: a spin about an axis through its origin, after its own rotation, and an
/// oscillating translation `offset · sin(2π t / period)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// The static pose the motion starts from.
    pub translate: DVec3,
    pub rotate_degrees: DVec3,
    pub scale: Length,
    /// The axis and the speed in degrees per second.
    pub spin: Option<(Direction, f64)>,
    /// The amplitude and the period in seconds.
    pub oscillate: Option<(DVec3, Length)>,
}

impl Animation {
    /// The transform at time `t` seconds.
    pub fn transform_at(&self, t: f64) -> Transform {
        let mut translate = self.translate;
        if let Some((offset, period)) = self.oscillate {
            translate += offset * (2.0 * std::f64::consts::PI * t / period.get()).sin();
        }
        let mut r = Transform::euler(self.rotate_degrees);
        if let Some((axis, speed)) = self.spin {
            r = DMat3::from_axis_angle(axis.get(), (speed * t).to_radians()) * r;
        }
        Transform::from_rotation(translate, r, self.scale)
    }
}

/// Displacement: the surface moves out by `amplitude · H`, H a height map in [0, 1] read by
/// its [`Projection`] (mirrored, so that the map repeats without seams). The distance becomes
/// the bound `(d − amplitude · H) / (1 + amplitude · L)`, L the Lipschitz constant of H per
/// unit of local length ([`Displace::lipschitz`], derived in `docs/scene-format.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct Displace {
    pub map: crate::heightmap::HeightMap,
    pub amplitude: Length,
    pub tile: Length,
    /// The map's largest slope per unit of local length, `sqrt(du² + dv²) / tile`.
    pub slope: f64,
    pub projection: Projection,
}

/// How a displacement map covers an object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Along the local y axis, u = x / tile, v = z / tile: floors and terrain. Steep sides
    /// show the map stretched.
    Planar,
    /// Three planar maps, along x, y and z, blended by weights `w_i = (p_i⁴ + δ) / Σ (p_j⁴ +
    /// δ)` of the point `p = (q − center) / half` in the object's box (δ =
    /// [`TRIPLANAR_DELTA`]): each face of a box-like object takes the map that faces it.
    Triplanar { center: DVec3, half: DVec3 },
}

/// The triplanar weights' floor δ = (1/2)⁴: inside the box's inner half the three maps blend
/// evenly, which keeps the weights' gradient, and so the bound's divisor, finite.
pub const TRIPLANAR_DELTA: f64 = 0.0625;

impl Displace {
    pub fn new(
        map: crate::heightmap::HeightMap,
        amplitude: Length,
        tile: Length,
        projection: Projection,
    ) -> Self {
        let (du, dv) = map.slope_bounds();
        Self {
            slope: (du * du + dv * dv).sqrt() / tile.get(),
            map,
            amplitude,
            tile,
            projection,
        }
    }

    /// The Lipschitz constant of H per unit of local length. Planar: the map's slope L.
    /// Triplanar: L + √3 / (δ^¼ · min half), the blend's share (`docs/scene-format.md`).
    pub fn lipschitz(&self) -> f64 {
        match self.projection {
            Projection::Planar => self.slope,
            Projection::Triplanar { half, .. } => {
                self.slope + 3f64.sqrt() / (TRIPLANAR_DELTA.powf(0.25) * half.min_element())
            }
        }
    }

    /// 1 / (1 + amplitude · lipschitz): what keeps the displaced distance a bound.
    pub fn inv_bound(&self) -> f64 {
        1.0 / (1.0 + self.amplitude.get() * self.lipschitz())
    }
}

/// Rigid transform plus uniform scale; the point moves by the inverse.
#[derive(Clone, Debug, PartialEq)]
pub struct Transform {
    pub translate: DVec3,
    /// Rows of the inverse (transposed) rotation matrix.
    pub inverse_rotation_rows: [DVec3; 3],
    pub scale: Length,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translate: DVec3::ZERO,
            inverse_rotation_rows: [DVec3::X, DVec3::Y, DVec3::Z],
            scale: Length::ONE,
        }
    }
}

impl Transform {
    /// From a translation, Euler angles in degrees (applied about x, then y, then z) and a scale.
    pub fn new(translate: DVec3, rotate_degrees: DVec3, scale: Length) -> Self {
        Self::from_rotation(translate, Self::euler(rotate_degrees), scale)
    }

    /// The rotation of Euler angles in degrees, applied about x, then y, then z.
    pub fn euler(rotate_degrees: DVec3) -> DMat3 {
        DMat3::from_rotation_z(rotate_degrees.z.to_radians())
            * DMat3::from_rotation_y(rotate_degrees.y.to_radians())
            * DMat3::from_rotation_x(rotate_degrees.x.to_radians())
    }

    /// From a translation, a rotation matrix and a scale.
    pub fn from_rotation(translate: DVec3, r: DMat3, scale: Length) -> Self {
        // The inverse of a rotation is its transpose: its rows are the columns of `r`.
        Self {
            translate,
            inverse_rotation_rows: [r.x_axis, r.y_axis, r.z_axis],
            scale,
        }
    }
}

/// Finite repetition: `count[i]` instances along axis i, `period[i]` apart, centred.
#[derive(Clone, Debug, PartialEq)]
pub struct Repeat {
    pub period: Extent3,
    pub count: [u32; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsgOp {
    Union,
    Intersection,
    /// The first child minus all the others.
    Difference,
}

/// Primitives and combinations. All lengths positive and finite.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Plane {
        normal: Direction,
        offset: f64,
    },
    Sphere {
        center: DVec3,
        radius: Length,
    },
    Box {
        center: DVec3,
        half_extents: Extent3,
    },
    /// `radius` does not exceed the smallest half extent.
    RoundBox {
        center: DVec3,
        half_extents: Extent3,
        radius: Length,
    },
    /// `minor_radius <= major_radius`.
    Torus {
        center: DVec3,
        major_radius: Length,
        minor_radius: Length,
    },
    /// `a != b`.
    Capsule {
        a: DVec3,
        b: DVec3,
        radius: Length,
    },
    Cylinder {
        center: DVec3,
        radius: Length,
        height: Length,
    },
    /// The radii are finite, at least 0, and not both 0.
    Cone {
        center: DVec3,
        height: Length,
        radius_bottom: f64,
        radius_top: f64,
    },
    Csg {
        op: CsgOp,
        children: Vec<Object>,
        /// Smoothing width; `None` for the sharp operation.
        k: Option<Length>,
    },
    /// Terrain y = height · map(u, v) over the rectangle |x| ≤ size[0]/2, |z| ≤ size[1]/2 of
    /// the local frame (u = x / size[0] + 1/2, v = z / size[1] + 1/2), solid below the surface
    /// down to y = −depth. Its characteristic function is I(p) = [p_y ≥ h(p_x, p_z)].
    Heightfield(Heightfield),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    pub size: [Length; 2],
    pub height: Length,
    pub depth: Length,
    pub map: crate::heightmap::HeightMap,
    /// The largest slope |∇h| of the surface in local units, from the map's samples: the
    /// distance bound divides by sqrt(1 + lipschitz²).
    pub lipschitz: f64,
}

impl Heightfield {
    pub fn new(
        size: [Length; 2],
        height: Length,
        depth: Length,
        map: crate::heightmap::HeightMap,
    ) -> Self {
        let (du, dv) = map.slope_bounds();
        let (sx, sz) = (
            du * height.get() / size[0].get(),
            dv * height.get() / size[1].get(),
        );
        Self {
            size,
            height,
            depth,
            map,
            lipschitz: (sx * sx + sz * sz).sqrt(),
        }
    }
}

impl Object {
    /// Whether the volumetric estimator treats this object as its own factor of the product of
    /// characteristic functions (a top-level height field with no repetition or distance
    /// modifier), reading its surface directly instead of by a Taylor step on the scene.
    pub fn is_height_field_factor(&self) -> bool {
        matches!(self.shape, Shape::Heightfield(_))
            && self.repeat.is_none()
            && self.round.is_none()
            && self.shell.is_none()
            && self.displace.is_none()
    }

    /// Whether the volumetric estimator treats this top-level object's displacement as a
    /// height field in its tangent space (the paper's self-occlusion factor) and the rest of
    /// the scene sees its undisplaced base.
    pub fn is_relief_factor(&self) -> bool {
        self.displace.is_some()
    }

    /// An object with no transform or modifier.
    pub fn plain(shape: Shape) -> Self {
        Self {
            shape,
            transform: Transform::default(),
            repeat: None,
            round: None,
            shell: None,
            displace: None,
            animation: None,
            albedo: None,
            place: Place::default(),
        }
    }
}

impl Scene {
    /// Whether any object moves over time.
    pub fn is_animated(&self) -> bool {
        fn moves(o: &Object) -> bool {
            o.animation.is_some()
                || matches!(&o.shape, Shape::Csg { children, .. } if children.iter().any(moves))
        }
        self.objects.iter().any(moves)
    }

    /// Every height map the scene reads: each object's height field, then its displacement,
    /// children before their parent, in order (the order of the GPU's `heights` buffer).
    pub fn height_maps(&self) -> Vec<&crate::heightmap::HeightMap> {
        self.height_map_owners()
            .into_iter()
            .map(|(m, _)| m)
            .collect()
    }

    /// [`Scene::height_maps`], each with the object it belongs to.
    pub fn height_map_owners(&self) -> Vec<(&crate::heightmap::HeightMap, &Object)> {
        type Owned<'a> = (&'a crate::heightmap::HeightMap, &'a Object);
        fn visit<'a>(o: &'a Object, out: &mut Vec<Owned<'a>>) {
            match &o.shape {
                Shape::Csg { children, .. } => children.iter().for_each(|c| visit(c, out)),
                Shape::Heightfield(hf) => out.push((&hf.map, o)),
                _ => {}
            }
            if let Some(dp) = &o.displace {
                out.push((&dp.map, o));
            }
        }
        let mut out = Vec::new();
        self.objects.iter().for_each(|o| visit(o, &mut out));
        out
    }

    /// The scene at time `t` seconds: each animated object in its pose then.
    pub fn at_time(&self, t: f64) -> Scene {
        fn pose(o: &mut Object, t: f64) {
            if let Some(a) = &o.animation {
                o.transform = a.transform_at(t);
            }
            if let Shape::Csg { children, .. } = &mut o.shape {
                children.iter_mut().for_each(|c| pose(c, t));
            }
        }
        let mut s = self.clone();
        s.objects.iter_mut().for_each(|o| pose(o, t));
        s
    }

    /// The same scene with camera and geometry moved by `offset`, computed in f64.
    pub fn translated(&self, offset: DVec3) -> Scene {
        let mut s = self.clone();
        s.camera.position += offset;
        s.camera.look_at += offset;
        for o in &mut s.objects {
            translate_object(o, offset);
        }
        s
    }

    /// The same scene scaled by `s` about the origin, R included: camera, objects and AO radius.
    pub fn scaled(&self, s: f64) -> Scene {
        let mut out = self.clone();
        out.camera.position *= s;
        out.camera.look_at *= s;
        if let Ok(r) = Length::new(self.ao.radius.get() * s) {
            out.ao.radius = r;
        }
        for o in &mut out.objects {
            o.transform.translate *= s;
            if let Ok(k) = Length::new(o.transform.scale.get() * s) {
                o.transform.scale = k;
            }
        }
        out
    }

    /// The scene in camera-relative coordinates (the camera at the origin), so that f32
    /// positions keep their precision however far the scene lies from the world origin.
    /// Renderers evaluate this; the shift is exact to f64 rounding.
    pub fn camera_relative(&self) -> Scene {
        self.translated(-self.camera.position)
    }
}

/// Moves one object by `offset`. Where the object has its own frame (a rotation, a scale or a
/// repetition) only its translation moves; otherwise the shape's own coordinates move, so that
/// no large offset is left to cancel in f32 against the point.
fn translate_object(o: &mut Object, offset: DVec3) {
    let t = &o.transform;
    let plain_frame = t.inverse_rotation_rows == [DVec3::X, DVec3::Y, DVec3::Z]
        && t.scale == Length::ONE
        && o.repeat.is_none();
    if !plain_frame {
        o.transform.translate += offset;
        return;
    }
    // With no rotation or scale, moving the translation or the shape is the same; fold the
    // existing translation into the shape first so that nothing large is left in it.
    let shift = offset + o.transform.translate;
    o.transform.translate = DVec3::ZERO;
    match &mut o.shape {
        Shape::Plane { normal, offset: d } => *d += normal.get().dot(shift),
        Shape::Sphere { center, .. }
        | Shape::Box { center, .. }
        | Shape::RoundBox { center, .. }
        | Shape::Torus { center, .. }
        | Shape::Cylinder { center, .. }
        | Shape::Cone { center, .. } => *center += shift,
        Shape::Capsule { a, b, .. } => {
            *a += shift;
            *b += shift;
        }
        Shape::Csg { children, .. } => {
            for c in children {
                translate_object(c, shift);
            }
        }
        // A height field has no centre of its own: its frame moves.
        Shape::Heightfield(_) => o.transform.translate = shift,
    }
}
