//! Scene files: the RON format (docs/scene-format.md), parsed with serde and then validated and
//! normalised once, so that the renderer never sees a bad value.
//!
//! Errors name the file, the line:column where the parser gives one, and the field path
//! (`objects[3].shape.radius`).

use super::obj::ObjError;
use super::{Fog, Object, Scene};
use crate::animation::{CameraPath, Keyframe, Keyframes, Orbit};
use crate::camera::{Camera, MIN_UP_SINE};
use crate::light::Light;
use crate::material::Material;
use crate::math::{Color, Real, Similarity, Vec3};
use crate::shape::{Checker, Cone, Cuboid, JuliaPlane, MeshData, Plane, Shape, Sphere};
use crate::texture::{ImageTexture, TextureError};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Deepest recursion a scene may ask for; the stack and the image gain nothing beyond it.
pub const MAX_DEPTH_LIMIT: u32 = 64;
/// Most Julia iterations a scene may ask for, so that one pixel stays cheap.
pub const MAX_JULIA_ITERATIONS: u32 = 100_000;

/// Largest magnitude of any number in a scene file: intersection tests square coordinates and
/// lengths and add a few such squares, which must stay finite (a sphere of radius 1e160 would
/// otherwise load and render black). 1e150 squared, times the dozen a quadratic sums, is far
/// below f64's 1.8e308.
#[cfg(not(feature = "f32"))]
pub const MAX_MAGNITUDE: Real = 1e150;
/// Largest magnitude of any number in a scene file, for f32's 3.4e38 (see the f64 value).
#[cfg(feature = "f32")]
pub const MAX_MAGNITUDE: Real = 1e18;

/// Why a scene file was refused.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene '{file}'")]
    Read {
        /// The scene file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not a scene: bad syntax, an unknown or missing field, a wrong type.
    #[error("{file}:{line}:{column}: {}{message}", at_path(path))]
    Parse {
        /// The scene file.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The field being read, `objects[2].shape` style; empty at the top level.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The scene parsed but a value is unusable (non-finite, out of range, degenerate, unknown
    /// material name...).
    #[error("{file}: {path}: {message}")]
    Invalid {
        /// The scene file.
        file: String,
        /// The offending field, `objects[2].shape.radius` style.
        path: String,
        /// What is wrong.
        message: String,
    },
}

fn at_path(path: &str) -> String {
    if path.is_empty() || path == "." {
        String::new()
    } else {
        format!("{path}: ")
    }
}

/// A scene file as written: the file's own vocabulary, before validation.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    camera: Camera,
    #[serde(default)]
    background: Color,
    #[serde(default = "white")]
    ambient: Color,
    #[serde(default = "default_depth")]
    max_depth: u32,
    #[serde(default)]
    fog: Option<Fog>,
    #[serde(default)]
    lights: Vec<LightDef>,
    #[serde(default, deserialize_with = "unique_names")]
    materials: BTreeMap<String, Material>,
    objects: Vec<ObjectDef>,
    #[serde(default)]
    animation: Option<AnimationDef>,
}

fn white() -> Color {
    Color::ONE
}

fn default_depth() -> u32 {
    Scene::default().max_depth
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
enum LightDef {
    Point {
        position: Vec3,
        color: Color,
    },
    Spot {
        position: Vec3,
        direction: Vec3,
        cutoff_deg: Real,
        color: Color,
    },
}

/// A camera path ([`CameraPath`]): `Orbit(frames: 120, ...)` or `Keys(fps: 24, keys: [...])`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
enum AnimationDef {
    Orbit {
        frames: u32,
        #[serde(default)]
        center: Option<Vec3>,
        #[serde(default)]
        axis: Option<Vec3>,
        #[serde(default = "one_turn")]
        turns: Real,
    },
    Keys {
        #[serde(default = "film_rate")]
        fps: Real,
        keys: Vec<KeyDef>,
    },
}

fn one_turn() -> Real {
    1.0
}

fn film_rate() -> Real {
    24.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyDef {
    time: Real,
    eye: Vec3,
    look_at: Vec3,
    #[serde(default)]
    fov_y_deg: Option<Real>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDef {
    shape: ShapeDef,
    material: MaterialRef,
    /// An image file whose colour replaces the material's, relative to the scene file.
    #[serde(default)]
    texture: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
enum ShapeDef {
    Sphere {
        center: Vec3,
        radius: Real,
    },
    Plane {
        #[serde(deserialize_with = "exactly")]
        corners: [Vec3; 4],
        #[serde(default)]
        checker: Option<CheckerDef>,
    },
    Cone {
        base: Vec3,
        radius: Real,
        height: Real,
    },
    /// A box; `Cube`, its first name, is still accepted.
    #[serde(alias = "Cube")]
    Box {
        min: Vec3,
        max: Vec3,
        #[serde(default)]
        rotation_y_deg: Real,
    },
    /// A triangle mesh from an OBJ file, its path relative to the scene file.
    Mesh {
        path: String,
        #[serde(default)]
        transform: TransformDef,
    },
    Julia {
        #[serde(deserialize_with = "exactly")]
        corners: [Vec3; 4],
        #[serde(default = "julia_c")]
        c: (Real, Real),
        #[serde(default = "julia_r")]
        r: Real,
        #[serde(default = "julia_iterations")]
        max_iterations: u32,
    },
}

/// How a mesh is placed: scaled (uniformly) about its file's origin, then turned by `rotate`
/// (an axis and degrees, counter-clockwise looking down the axis), then moved by `translate`.
/// A field left out keeps its value of the identity ([`Default`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct TransformDef {
    scale: Real,
    rotate: Option<(Vec3, Real)>,
    translate: Vec3,
}

impl Default for TransformDef {
    fn default() -> Self {
        Self {
            scale: 1.0,
            rotate: None,
            translate: Vec3::ZERO,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckerDef {
    size: Real,
    #[serde(deserialize_with = "exactly")]
    colors: [Color; 2],
}

/// A fixed-length array written as a RON list, `[a, b, c]` (serde's own arrays want tuples).
fn exactly<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let items = Vec::<T>::deserialize(deserializer)?;
    let count = items.len();
    items
        .try_into()
        .map_err(|_| de::Error::invalid_length(count, &format!("a list of {N}").as_str()))
}

fn report_julia() -> JuliaPlane {
    JuliaPlane::new(Plane::new(Vec3::ZERO, Vec3::X, Vec3::X + Vec3::Y, Vec3::Y))
}
fn julia_c() -> (Real, Real) {
    report_julia().c
}
fn julia_r() -> Real {
    report_julia().r
}
fn julia_iterations() -> u32 {
    report_julia().max_iterations
}

/// A material by name (`"glass"`) or written in place (`(color: (1, 0, 0))`, or `()` for the
/// default material, as in `materials`).
#[derive(Debug)]
enum MaterialRef {
    Named(String),
    Inline(Box<Material>),
}

impl<'de> Deserialize<'de> for MaterialRef {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct RefVisitor;
        impl<'de> Visitor<'de> for RefVisitor {
            type Value = MaterialRef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a material name in quotes or a material `(color: ..., ...)`")
            }
            fn visit_str<E: de::Error>(self, name: &str) -> Result<MaterialRef, E> {
                Ok(MaterialRef::Named(name.to_owned()))
            }
            fn visit_unit<E: de::Error>(self) -> Result<MaterialRef, E> {
                Ok(MaterialRef::Inline(Box::default()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialRef, A::Error> {
                Material::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|m| MaterialRef::Inline(Box::new(m)))
            }
        }
        deserializer.deserialize_any(RefVisitor)
    }
}

/// The RON options scene files are read with: `Some(...)` may be left out around optional
/// values (`fog: (color: ..., end: 450)`).
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Reads and validates the scene file at `path`.
pub fn load_file(path: &Path) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let text =
        super::input::read_file(path, super::input::max_input_bytes()).map_err(|source| {
            SceneError::Read {
                file: file.clone(),
                source,
            }
        })?;
    let mut scene = parse_in(&text, &file, path.parent().unwrap_or(Path::new("")))?;
    scene.sources.insert(0, path.to_owned());
    Ok(scene)
}

/// The files the scene file at `path` is read from: itself, then the meshes and textures it
/// names (as [`Scene::sources`] lists them), as far as it parses; nothing is validated or
/// loaded. For live reload after a save that did not load: a mesh the scene names but that is
/// missing yet is watched for.
pub fn files_named(path: &Path) -> Vec<PathBuf> {
    let mut files = vec![path.to_owned()];
    let Ok(text) = super::input::read_file(path, super::input::max_input_bytes()) else {
        return files;
    };
    if let Ok(scene_file) = read_scene_file(&text, &path.display().to_string()) {
        files.extend(sources_of(
            &scene_file,
            path.parent().unwrap_or(Path::new("")),
        ));
    }
    files
}

/// Parses and validates scene text; `file` names it in errors, and the files it refers to
/// (meshes) are found from the working directory. (A scene moved or scaled as a whole is
/// [`Scene::transformed`].)
pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
    parse_in(text, file, Path::new(""))
}

/// [`parse`], with the files the scene refers to found relative to `dir`: the directory of
/// the scene file.
pub fn parse_in(text: &str, file: &str, dir: &Path) -> Result<Scene, SceneError> {
    let scene_file = read_scene_file(text, file)?;
    build(scene_file, dir).map_err(|Invalid { path, message }| SceneError::Invalid {
        file: file.to_owned(),
        path: one_line(&path),
        message: one_line(&message),
    })
}

/// The scene text parsed, not validated yet; `file` names it in errors.
fn read_scene_file(text: &str, file: &str) -> Result<SceneFile, SceneError> {
    let parse_error = |e: ron::error::SpannedError, path: String| SceneError::Parse {
        file: file.to_owned(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: one_line(&with_first_definition(
            with_hint(in_the_files_words(
                without_outer(e.code),
                &known_path(&path),
            )),
            text,
        )),
        path: one_line(&known_path(&path)),
    };
    let options = ron_options();
    let mut de = ron::Deserializer::from_str_with_options(text, &options)
        .map_err(|e| parse_error(e, String::new()))?;
    let scene_file: SceneFile = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let spanned = de.span_error(e.into_inner());
        parse_error(spanned, path)
    })?;
    de.end()
        .map_err(|e| parse_error(de.span_error(e), String::new()))?;
    Ok(scene_file)
}

/// The meshes and textures `f` names, each once, joined to `dir` (the scene file's directory)
/// as the loader opens them.
fn sources_of(f: &SceneFile, dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for object in &f.objects {
        let mesh = match &object.shape {
            ShapeDef::Mesh { path, .. } => Some(path),
            _ => None,
        };
        for name in mesh.into_iter().chain(&object.texture) {
            if seen.insert(name.as_str()) {
                files.push(dir.join(name));
            }
        }
    }
    files
}

/// `path` without the segments the path tracker could not name (`?`: where the parser stopped
/// before it knew the next field), which would tell the reader nothing.
fn known_path(path: &str) -> String {
    path.split('.')
        .filter(|segment| *segment != "?")
        .collect::<Vec<_>>()
        .join(".")
}

/// The parser's error without the name of the Rust type it was filling ("... in `ObjectDef`"):
/// that name is this module's, not the file's, and the field path already says where.
fn without_outer(code: ron::Error) -> ron::Error {
    use ron::Error as E;
    match code {
        E::NoSuchEnumVariant {
            expected, found, ..
        } => E::NoSuchEnumVariant {
            expected,
            found,
            outer: None,
        },
        E::NoSuchStructField {
            expected, found, ..
        } => E::NoSuchStructField {
            expected,
            found,
            outer: None,
        },
        E::MissingStructField { field, .. } => E::MissingStructField { field, outer: None },
        E::DuplicateStructField { field, .. } => E::DuplicateStructField { field, outer: None },
        other => other,
    }
}

/// The parser's error `code` at field `path`, said in the file's words where the parser's
/// would name a type of the loader or hide what the file should say: a vector is written
/// `(x, y, z)` (glam's `DVec3` is the loader's name, and `[x, y, z]` is the likely slip), and
/// names are strings in quotes.
fn in_the_files_words(code: ron::Error, path: &str) -> String {
    use ron::Error as E;
    let field = path.rsplit('.').next().unwrap_or_default();
    let colour = field.starts_with("color") || ["background", "ambient"].contains(&field);
    let triple = if colour {
        "Expected a colour `(r, g, b)`: three numbers in parentheses"
    } else {
        "Expected a vector `(x, y, z)`: three numbers in parentheses"
    };
    match code {
        E::ExpectedNamedStructLike("DVec3" | "Vec3") => triple.to_owned(),
        E::ExpectedDifferentLength { expected, found } if expected.ends_with(" values") => {
            format!("{triple}, not {found}")
        }
        E::ExpectedString if path == "materials" => {
            "Expected a material name in double quotes, as in `\"glass\": (...)`".to_owned()
        }
        E::ExpectedString => "Expected a string in double quotes, `\"...\"`".to_owned(),
        other => other.to_string(),
    }
}

/// The parser's `message`, with a word on the one misspelling a reader of the README, written in
/// British English, is likely to make.
fn with_hint(message: String) -> String {
    if message.contains("field named `colour`") {
        format!("{message} (the field is spelled `color`)")
    } else {
        message
    }
}

/// Escapes control characters, so that names from the file (a material called "a\nb") cannot
/// split an error message over several lines.
fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A validation failure before the file name is attached.
#[derive(Debug)]
struct Invalid {
    path: String,
    message: String,
}

fn invalid(path: impl ToString, message: impl Into<String>) -> Invalid {
    Invalid {
        path: path.to_string(),
        message: message.into(),
    }
}

type Checked<T> = Result<T, Invalid>;

/// Every value finite and at most [`MAX_MAGNITUDE`] in size.
fn finite(path: &dyn fmt::Display, values: &[Real]) -> Checked<()> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(invalid(path, format!("must be a finite number, got {v}")));
    }
    match values.iter().find(|v| v.abs() > MAX_MAGNITUDE) {
        Some(v) => Err(invalid(
            path,
            format!("must be at most {MAX_MAGNITUDE:e} in size (its square must not overflow), got {v:e}"),
        )),
        None => Ok(()),
    }
}

fn finite_vec(path: &dyn fmt::Display, v: Vec3) -> Checked<Vec3> {
    finite(path, &v.to_array()).map(|()| v)
}

fn positive(path: &dyn fmt::Display, v: Real) -> Checked<Real> {
    finite(path, &[v])?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be positive, got {v}")))
    }
}

fn non_negative(path: &dyn fmt::Display, v: Real) -> Checked<Real> {
    finite(path, &[v])?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must not be negative, got {v}")))
    }
}

/// A direction: finite and not zero; returned normalised.
fn direction(path: &dyn fmt::Display, v: Vec3) -> Checked<Vec3> {
    finite_vec(path, v)?;
    v.try_normalize()
        .ok_or_else(|| invalid(path, "must not be a zero-length direction"))
}

fn color(path: &dyn fmt::Display, c: Color) -> Checked<Color> {
    finite_vec(path, c)?;
    if c.min_element() < 0.0 {
        return Err(invalid(
            path,
            format!("colour channels must not be negative, got {c}"),
        ));
    }
    Ok(c)
}

fn build(f: SceneFile, dir: &Path) -> Checked<Scene> {
    let sources = sources_of(&f, dir);
    let camera = check_camera(f.camera)?;
    let animation = f
        .animation
        .map(|a| check_animation(a, &camera))
        .transpose()?;
    let background = color(&"background", f.background)?;
    let ambient = color(&"ambient", f.ambient)?;
    if f.max_depth > MAX_DEPTH_LIMIT {
        return Err(invalid(
            "max_depth",
            format!("must be at most {MAX_DEPTH_LIMIT}, got {}", f.max_depth),
        ));
    }
    let fog = f.fog.map(check_fog).transpose()?;
    let lights = f
        .lights
        .into_iter()
        .enumerate()
        .map(|(i, l)| check_light(&format!("lights[{i}]"), l))
        .collect::<Checked<Vec<_>>>()?;
    let materials = f
        .materials
        .into_iter()
        .map(|(name, m)| {
            Ok((
                name.clone(),
                check_material(&format!("materials.{}", shown(&name)), m)?,
            ))
        })
        .collect::<Checked<BTreeMap<_, _>>>()?;
    // A file named by several objects is decoded once, and its texels (or triangles) shared.
    let mut textures = Textures::default();
    let mut meshes = Meshes::default();
    let objects = f
        .objects
        .into_iter()
        .enumerate()
        .map(|(i, o)| {
            let path = format!("objects[{i}]");
            let material = match o.material {
                MaterialRef::Named(name) => materials.get(&name).cloned().ok_or_else(|| {
                    let known: Vec<_> = materials.keys().map(String::as_str).collect();
                    invalid(
                        format!("{path}.material"),
                        format!(
                            "unknown material \"{}\" (defined: {})",
                            shown(&name),
                            list(&known)
                        ),
                    )
                })?,
                MaterialRef::Inline(m) => check_material(&format_args!("{path}.material"), *m)?,
            };
            // The shape is checked before the texture's file is read: that may be large.
            if o.texture.is_some() {
                texturable(&format_args!("{path}.texture"), &o.shape)?;
            }
            let shape = check_shape(&format_args!("{path}.shape"), o.shape, dir, &mut meshes)?;
            let object = Object::boxed(shape.shape, material);
            let Some(file) = o.texture else {
                return Ok(object);
            };
            let at = format!("{path}.texture");
            if !shape.has_uvs {
                return Err(invalid(
                    at,
                    format!(
                        "the mesh {} has no texture coordinates (a `vt` at every face corner), which a texture needs",
                        shape.file.as_deref().unwrap_or("file"),
                    ),
                ));
            }
            Ok(object.with_texture(textures.load(&at, &file, dir)?))
        })
        .collect::<Checked<Vec<_>>>()?;
    Ok(Scene {
        camera,
        background,
        ambient,
        max_depth: f.max_depth,
        fog,
        lights,
        objects,
        sources,
        animation,
    })
}

/// Names from the file in a message: at most [`LISTED`] of them, each [`shown`].
fn list(names: &[&str]) -> String {
    if names.is_empty() {
        return "none".into();
    }
    let mut shown: Vec<String> = names.iter().take(LISTED).map(|n| shown(n)).collect();
    if names.len() > LISTED {
        shown.push(format!("… ({} in all)", names.len()));
    }
    shown.join(", ")
}

/// Most names an error lists.
const LISTED: usize = 20;

/// Longest name from the file an error quotes whole, in characters.
const SHOWN_CHARS: usize = 60;

/// A name from the file as an error quotes it: whole if short, else its first
/// [`SHOWN_CHARS`] characters, an ellipsis and its length, so that a 10 MB name cannot make a
/// 10 MB message.
fn shown(name: &str) -> String {
    shown_up_to(name, SHOWN_CHARS)
}

/// Longest path an error quotes whole, in characters: Linux's `PATH_MAX`, so that any path the
/// system can open is shown whole.
const PATH_CHARS: usize = 4096;

/// `text` whole if at most `chars` characters long, else its first `chars`, an ellipsis and
/// its length.
fn shown_up_to(text: &str, chars: usize) -> String {
    if text.chars().count() <= chars {
        return text.to_owned();
    }
    let head: String = text.chars().take(chars).collect();
    format!("{head}… ({} bytes)", text.len())
}

/// How [`unique_names`] ends its refusal, after the quoted name.
const DEFINED_TWICE: &str = " is defined twice";

/// `message` with, for a material defined twice, where both definitions are in `text`: the
/// parser stops after the second one's value, and the author needs both keys to choose. They
/// are the first two `"name":` in the text, as only the `materials` map has quoted keys; a name
/// shortened in the message ([`shown`]) or written with escapes is not looked for.
fn with_first_definition(message: String, text: &str) -> String {
    let Some(quoted) = message
        .strip_suffix(DEFINED_TWICE)
        .and_then(|m| m.strip_prefix("material "))
    else {
        return message;
    };
    if quoted.contains('…') || quoted.contains('\\') {
        return message;
    }
    let at = |offset: usize| {
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        format!("{line}:{column}")
    };
    let mut keys = text
        .match_indices(quoted)
        .filter(|(end, _)| text[end + quoted.len()..].trim_start().starts_with(':'))
        .map(|(offset, _)| at(offset));
    match (keys.next(), keys.next()) {
        (Some(first), Some(second)) => format!("{message}: at {first} and {second}"),
        _ => message,
    }
}

/// The `materials` map, refusing a name given twice: a map would keep the last silently, and
/// the file's author would edit the one that does not count.
fn unique_names<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<BTreeMap<String, Material>, D::Error> {
    struct Unique;
    impl<'de> Visitor<'de> for Unique {
        type Value = BTreeMap<String, Material>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a map of material names to materials")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((name, material)) = map.next_entry::<String, Material>()? {
                if out.contains_key(&name) {
                    return Err(de::Error::custom(format!(
                        "material \"{}\"{DEFINED_TWICE}",
                        shown(&name)
                    )));
                }
                out.insert(name, material);
            }
            Ok(out)
        }
    }
    deserializer.deserialize_map(Unique)
}

fn check_camera(c: Camera) -> Checked<Camera> {
    finite_vec(&"camera.eye", c.eye)?;
    finite_vec(&"camera.look_at", c.look_at)?;
    // The difference of two coordinates within MAX_MAGNITUDE may be twice that: it is not
    // checked against the limit (an eye at 1e150 looking at -1e150 is a fine camera).
    let view = c
        .view()
        .ok_or_else(|| invalid("camera.look_at", "must differ from camera.eye"))?;
    let up = direction(&"camera.up", c.up)?;
    if view.cross(up).length() < MIN_UP_SINE {
        return Err(invalid(
            "camera.up",
            "must not be parallel to the view direction",
        ));
    }
    field_of_view(&"camera.fov_y_deg", c.fov_y_deg)?;
    Ok(Camera { up, ..c })
}

/// A camera path for the scene camera `camera` (checked already), which gives the defaults: an
/// orbit's centre and axis, the keys' up and missing fields of view.
fn check_animation(a: AnimationDef, camera: &Camera) -> Checked<CameraPath> {
    match a {
        AnimationDef::Orbit {
            frames,
            center,
            axis,
            turns,
        } => {
            let at = "animation.Orbit";
            if frames == 0 {
                return Err(invalid(format!("{at}.frames"), "must be at least 1, got 0"));
            }
            let center = center
                .map(|c| finite_vec(&format_args!("{at}.center"), c))
                .transpose()?;
            let axis = axis
                .map(|a| direction(&format_args!("{at}.axis"), a))
                .transpose()?;
            finite(&format_args!("{at}.turns"), &[turns])?;
            // Every point the orbit carries must stay within the limits that keep the
            // scene's squares finite: a point p keeps its distance from the centre c, so no
            // coordinate of it passes |c| + |p − c|.
            let c = center.unwrap_or(camera.look_at);
            for (name, p) in [
                ("camera.eye", camera.eye),
                ("camera.look_at", camera.look_at),
            ] {
                let reach = c.abs().max_element() + (p - c).length();
                if reach > MAX_MAGNITUDE {
                    return Err(invalid(
                        at,
                        format!(
                            "the orbit carries {name} up to {reach:e} from the origin, beyond the limit of {MAX_MAGNITUDE:e}"
                        ),
                    ));
                }
            }
            Ok(CameraPath::Orbit(Orbit {
                frames,
                center,
                axis,
                turns,
            }))
        }
        AnimationDef::Keys { fps, keys } => check_keys(fps, keys, camera).map(CameraPath::Keys),
    }
}

/// Keyframes for the scene camera `camera`: at least two, in strictly increasing time, each a
/// camera that makes an image with `camera`'s up and, where the key gives none, its field of
/// view.
fn check_keys(fps: Real, keys: Vec<KeyDef>, camera: &Camera) -> Checked<Keyframes> {
    let at = "animation.Keys";
    let fps = positive(&format_args!("{at}.fps"), fps)?;
    if keys.len() < 2 {
        return Err(invalid(
            format!("{at}.keys"),
            format!(
                "needs at least 2 keys, got {} (a camera that stays put needs no animation)",
                keys.len()
            ),
        ));
    }
    let mut checked: Vec<Keyframe> = Vec::with_capacity(keys.len());
    for (i, key) in keys.into_iter().enumerate() {
        let at = format!("{at}.keys[{i}]");
        finite(&format_args!("{at}.time"), &[key.time])?;
        if let Some(before) = checked.last() {
            if key.time <= before.time {
                return Err(invalid(
                    format!("{at}.time"),
                    format!(
                        "must be later than keys[{}].time ({}), got {}",
                        i - 1,
                        before.time,
                        key.time
                    ),
                ));
            }
        }
        let eye = finite_vec(&format_args!("{at}.eye"), key.eye)?;
        let look_at = finite_vec(&format_args!("{at}.look_at"), key.look_at)?;
        if let Some(fov) = key.fov_y_deg {
            field_of_view(&format_args!("{at}.fov_y_deg"), fov)?;
        }
        let view = Camera {
            eye,
            look_at,
            ..camera.clone()
        }
        .view()
        .ok_or_else(|| invalid(format!("{at}.look_at"), "must differ from eye"))?;
        if view.cross(camera.up).length() < MIN_UP_SINE {
            return Err(invalid(
                format!("{at}.look_at"),
                "the view from eye to look_at must not be parallel to camera.up",
            ));
        }
        checked.push(Keyframe {
            time: key.time,
            eye,
            look_at,
            fov_y_deg: key.fov_y_deg,
        });
    }
    let (first, last) = (checked[0].time, checked[checked.len() - 1].time);
    let path = Keyframes { fps, keys: checked };
    // frames() saturates at u32::MAX: a longer path would lose its end. (Times and fps are
    // finite, so the span is not NaN; in f32 it may be infinite, and is refused.)
    let span = (last - first) * fps;
    if span >= u32::MAX as Real - 1.0 {
        return Err(invalid(
            at,
            format!(
                "the keys' {} s at {fps} frames a second are more than {} frames",
                last - first,
                u32::MAX
            ),
        ));
    }
    Ok(path)
}

/// A field of view in degrees, between 0 and 180 exclusive.
fn field_of_view(path: &dyn fmt::Display, fov_y_deg: Real) -> Checked<Real> {
    finite(path, &[fov_y_deg])?;
    if fov_y_deg > 0.0 && fov_y_deg < 180.0 {
        Ok(fov_y_deg)
    } else {
        Err(invalid(
            path,
            format!("must be between 0 and 180 degrees, got {fov_y_deg}"),
        ))
    }
}

fn check_fog(fog: Fog) -> Checked<Fog> {
    Ok(Fog {
        color: color(&"fog.color", fog.color)?,
        end: positive(&"fog.end", fog.end)?,
        vignette: non_negative(&"fog.vignette", fog.vignette)?,
    })
}

fn check_light(path: &str, light: LightDef) -> Checked<Light> {
    Ok(match light {
        LightDef::Point { position, color: c } => Light::point(
            finite_vec(&format!("{path}.Point.position"), position)?,
            color(&format!("{path}.Point.color"), c)?,
        ),
        LightDef::Spot {
            position,
            direction: d,
            cutoff_deg,
            color: c,
        } => {
            let path = format!("{path}.Spot");
            let angle_path = format!("{path}.cutoff_deg");
            finite(&angle_path, &[cutoff_deg])?;
            if !(cutoff_deg > 0.0 && cutoff_deg < 90.0) {
                return Err(invalid(
                    angle_path,
                    format!("must be between 0 and 90 degrees (exclusive), got {cutoff_deg}"),
                ));
            }
            Light::spot(
                finite_vec(&format!("{path}.position"), position)?,
                direction(&format!("{path}.direction"), d)?,
                cutoff_deg,
                color(&format!("{path}.color"), c)?,
            )
        }
    })
}

fn check_material(path: &dyn fmt::Display, m: Material) -> Checked<Material> {
    // The paths are formatted only for an error: validating a large file stays cheap.
    Ok(Material {
        color: color(&format_args!("{path}.color"), m.color)?,
        ambient: non_negative(&format_args!("{path}.ambient"), m.ambient)?,
        diffuse: non_negative(&format_args!("{path}.diffuse"), m.diffuse)?,
        specular: non_negative(&format_args!("{path}.specular"), m.specular)?,
        shininess: non_negative(&format_args!("{path}.shininess"), m.shininess)?,
        reflectivity: non_negative(&format_args!("{path}.reflectivity"), m.reflectivity)?,
        transparency: non_negative(&format_args!("{path}.transparency"), m.transparency)?,
        refractivity: non_negative(&format_args!("{path}.refractivity"), m.refractivity)?,
        refractive_index: positive(&format_args!("{path}.refractive_index"), m.refractive_index)?,
    })
}

fn check_transform(path: &dyn fmt::Display, t: &TransformDef) -> Checked<Similarity> {
    let scale = positive(&format_args!("{path}.scale"), t.scale)?;
    let translate = finite_vec(&format_args!("{path}.translate"), t.translate)?;
    let rotation = match t.rotate {
        Some((axis, degrees)) => {
            let axis = direction(&format_args!("{path}.rotate"), axis)?;
            finite(&format_args!("{path}.rotate"), &[degrees])?;
            Similarity::rotation(axis, degrees.to_radians())
        }
        None => Similarity::IDENTITY,
    };
    Ok(Similarity::translation(translate).after(&rotation.after(&Similarity::scaling(scale))))
}

/// Files a scene's objects name, each loaded once however many objects name it: the textures,
/// and the meshes (every object that names an OBJ file places the same triangles and
/// hierarchy). Files are told apart by their canonical paths where they have one, so that
/// `a.png` and `./a.png` are one file.
struct Loaded<T> {
    loaded: HashMap<PathBuf, Arc<T>>,
}

impl<T> Default for Loaded<T> {
    fn default() -> Self {
        Self {
            loaded: HashMap::new(),
        }
    }
}

impl<T> Loaded<T> {
    /// What `file` holds: `load`ed the first time it is named, shared after.
    fn get(&mut self, file: &Path, load: impl FnOnce() -> Checked<T>) -> Checked<Arc<T>> {
        let key = std::fs::canonicalize(file).unwrap_or_else(|_| file.to_owned());
        if let Some(loaded) = self.loaded.get(&key) {
            return Ok(loaded.clone());
        }
        let loaded = Arc::new(load()?);
        self.loaded.insert(key, loaded.clone());
        Ok(loaded)
    }
}

/// The textures a scene's objects name.
type Textures = Loaded<ImageTexture>;

impl Textures {
    /// The texture in the file called `name` in the directory `dir` (for the field at `at`).
    fn load(&mut self, at: &str, name: &str, dir: &Path) -> Checked<Arc<ImageTexture>> {
        let file = &dir.join(name);
        self.get(file, || {
            ImageTexture::load(file).map_err(|e| {
                let message = match e {
                    TextureError::Read { source, .. } if source.kind() == ErrorKind::NotFound => {
                        not_found("texture", name, file, &source)
                    }
                    e => e.to_string(),
                };
                invalid(at, message)
            })
        })
    }
}

/// Why the `what` (mesh, texture) named `name` in the file, `joined` to the scene file's
/// directory, is not there: the path as written, and where it was looked for, in full.
fn not_found(what: &str, name: &str, joined: &Path, source: &std::io::Error) -> String {
    format!(
        "cannot read {what} \"{}\": looked for {} (paths are relative to the scene file's directory): {source}",
        shown(name),
        shown_up_to(&full_path(joined).display().to_string(), PATH_CHARS),
    )
}

/// `path` in full, as a message shows where a file was looked for: its longest part that
/// exists made canonical (`scenes/../meshes` is `meshes`), the rest appended with `..` taken
/// off lexically.
fn full_path(path: &Path) -> PathBuf {
    use std::path::Component;
    let Ok(absolute) = std::path::absolute(path) else {
        return path.to_owned();
    };
    let mut existing = absolute.as_path();
    let mut rest = Vec::new();
    let mut full = loop {
        if let Ok(canonical) = std::fs::canonicalize(existing) {
            break canonical;
        }
        match (existing.parent(), existing.components().next_back()) {
            (Some(parent), Some(last)) => {
                rest.push(last);
                existing = parent;
            }
            _ => return absolute,
        }
    };
    for component in rest.into_iter().rev() {
        match component {
            Component::ParentDir => {
                full.pop();
            }
            Component::CurDir => {}
            other => full.push(other),
        }
    }
    full
}

/// The meshes a scene's objects name, in their files' coordinates.
type Meshes = Loaded<MeshData>;

impl Meshes {
    /// The mesh in `file` (for the field at `at`); `name` is the path as the scene file gives
    /// it, for the message of a missing file.
    fn load(&mut self, at: &str, name: &str, file: &Path) -> Checked<Arc<MeshData>> {
        self.get(file, || {
            super::obj::read(file, MAX_MAGNITUDE).map_err(|e| {
                let message = match e {
                    ObjError::Read { source, .. } if source.kind() == ErrorKind::NotFound => {
                        not_found("mesh", name, file, &source)
                    }
                    e => e.to_string(),
                };
                invalid(at, message)
            })
        })
    }
}

/// Refuses a texture on a shape without texture coordinates, before its file is read: the
/// cone, the box and the Julia plane have none, and a checker already colours a plane.
fn texturable(at: &dyn fmt::Display, shape: &ShapeDef) -> Checked<()> {
    let without = |kind: &str| {
        Err(invalid(
            at,
            format!("a {kind} has no texture coordinates: a texture goes on a Sphere, a Plane or a Mesh with `vt` coordinates"),
        ))
    };
    match shape {
        ShapeDef::Sphere { .. } | ShapeDef::Mesh { .. } => Ok(()),
        ShapeDef::Plane { checker: None, .. } => Ok(()),
        ShapeDef::Plane { .. } => Err(invalid(
            at,
            "a Plane with a checker cannot also have a texture: both would colour it (leave one out)",
        )),
        ShapeDef::Cone { .. } => without("Cone"),
        ShapeDef::Box { .. } => without("Box"),
        ShapeDef::Julia { .. } => without("Julia plane (its colour is the set's)"),
    }
}

/// A checked shape, and what a texture on it needs to know.
struct CheckedShape {
    shape: Box<dyn Shape>,
    /// Whether it has texture coordinates: a mesh only if its file gave them.
    has_uvs: bool,
    /// A mesh's file, as errors name it.
    file: Option<String>,
}

fn check_shape(
    path: &dyn fmt::Display,
    shape: ShapeDef,
    dir: &Path,
    meshes: &mut Meshes,
) -> Checked<CheckedShape> {
    // Paths name the variant, as the parser's do: objects[2].shape.Sphere.radius.
    let kind = match &shape {
        ShapeDef::Sphere { .. } => "Sphere",
        ShapeDef::Plane { .. } => "Plane",
        ShapeDef::Cone { .. } => "Cone",
        ShapeDef::Box { .. } => "Box",
        ShapeDef::Julia { .. } => "Julia",
        ShapeDef::Mesh { .. } => "Mesh",
    };
    let at = &format_args!("{path}.{kind}");
    let plain = |shape: Box<dyn Shape>| CheckedShape {
        shape,
        has_uvs: true,
        file: None,
    };
    Ok(match shape {
        ShapeDef::Sphere { center, radius } => plain(Box::new(Sphere::new(
            finite_vec(&format_args!("{at}.center"), center)?,
            positive(&format_args!("{at}.radius"), radius)?,
        ))),
        ShapeDef::Plane { corners, checker } => plain(Box::new(check_plane(at, corners, checker)?)),
        ShapeDef::Cone {
            base,
            radius,
            height,
        } => plain(Box::new(Cone::new(
            finite_vec(&format_args!("{at}.base"), base)?,
            positive(&format_args!("{at}.radius"), radius)?,
            positive(&format_args!("{at}.height"), height)?,
        ))),
        ShapeDef::Box {
            min,
            max,
            rotation_y_deg,
        } => plain(Box::new(check_box(at, min, max, rotation_y_deg)?)),
        ShapeDef::Mesh {
            path: file,
            transform,
        } => {
            let by = check_transform(&format_args!("{at}.transform"), &transform)?;
            let joined = dir.join(&file);
            let at = format!("{at}.path");
            let data = meshes.load(&at, &file, &joined)?;
            let mesh = super::obj::place(&joined, data, &by, MAX_MAGNITUDE)
                .map_err(|e| invalid(at, e.to_string()))?;
            CheckedShape {
                has_uvs: mesh.has_uvs(),
                file: Some(joined.display().to_string()),
                shape: Box::new(mesh),
            }
        }
        ShapeDef::Julia {
            corners,
            c,
            r,
            max_iterations,
        } => plain(Box::new(check_julia(at, corners, c, r, max_iterations)?)),
    })
}

/// A quad at field path `at`, with its checker if it has one.
fn check_plane(
    at: &dyn fmt::Display,
    corners: [Vec3; 4],
    checker: Option<CheckerDef>,
) -> Checked<Plane> {
    let plane = check_quad(&format_args!("{at}.corners"), corners)?;
    let Some(checker) = checker else {
        return Ok(plane);
    };
    let colour = |k: usize| color(&format_args!("{at}.checker.colors[{k}]"), checker.colors[k]);
    Ok(plane.with_checker(Checker {
        size: positive(&format_args!("{at}.checker.size"), checker.size)?,
        colors: [colour(0)?, colour(1)?],
    }))
}

/// A box at field path `at`: finite corners, `max` above `min` on every axis.
fn check_box(at: &dyn fmt::Display, min: Vec3, max: Vec3, rotation_y_deg: Real) -> Checked<Cuboid> {
    let (min, max) = (
        finite_vec(&format_args!("{at}.min"), min)?,
        finite_vec(&format_args!("{at}.max"), max)?,
    );
    finite(&format_args!("{at}.rotation_y_deg"), &[rotation_y_deg])?;
    if !max.cmpgt(min).all() {
        return Err(invalid(
            format!("{at}.max"),
            format!("must be greater than min on every axis, got min {min}, max {max}"),
        ));
    }
    Ok(Cuboid::new(
        0.5 * (min + max),
        0.5 * (max - min),
        rotation_y_deg.to_radians(),
    ))
}

/// A Julia plane at field path `at`.
fn check_julia(
    at: &dyn fmt::Display,
    corners: [Vec3; 4],
    c: (Real, Real),
    r: Real,
    max_iterations: u32,
) -> Checked<JuliaPlane> {
    finite(&format_args!("{at}.c"), &[c.0, c.1])?;
    if !(1..=MAX_JULIA_ITERATIONS).contains(&max_iterations) {
        return Err(invalid(
            format!("{at}.max_iterations"),
            format!("must be 1 to {MAX_JULIA_ITERATIONS}, got {max_iterations}"),
        ));
    }
    Ok(JuliaPlane::with_parameters(
        check_quad(&format_args!("{at}.corners"), corners)?,
        c,
        positive(&format_args!("{at}.r"), r)?,
        max_iterations,
    ))
}

/// Corners must be finite, coplanar (within 1e-6 of the quad's size), span a non-zero area and
/// run around a convex outline, which is what the quad's inside test assumes. The checks are
/// made on the quad scaled to unit size about its centre, so that they hold alike at any
/// scale: on the corners as given, the cross products of 1e150-long edges are 1e300, and their
/// lengths overflow from edges of 1e77.
fn check_quad(path: &dyn fmt::Display, corners: [Vec3; 4]) -> Checked<Plane> {
    for (i, c) in corners.iter().enumerate() {
        finite_vec(&format!("{path}[{i}]"), *c)?;
    }
    let no_area = || {
        invalid(
            path,
            "the corners span no area (a degenerate or self-crossing quad)",
        )
    };
    // Each coordinate is at most MAX_MAGNITUDE: the centre and the offsets from it are finite.
    let centre = corners.iter().fold(Vec3::ZERO, |sum, &c| sum + 0.25 * c);
    let extent = corners
        .iter()
        .map(|&c| (c - centre).abs().max_element())
        .fold(0.0, Real::max);
    if extent == 0.0 {
        return Err(no_area());
    }
    let unit = corners.map(|c| (c - centre) / extent);
    let [a, b, c, d] = unit;
    let size = [b - a, c - a, d - a]
        .iter()
        .map(|e| e.length())
        .fold(0.0, Real::max);
    // The diagonals' cross product is twice the area vector of any planar quad.
    let area = 0.5 * (c - a).cross(d - b);
    // Written so that NaN is refused too.
    let min_area = 1e-12 * size * size;
    if area.length().partial_cmp(&min_area) != Some(std::cmp::Ordering::Greater) {
        return Err(no_area());
    }
    let n = area.normalize();
    if unit.iter().any(|&p| p.dot(n).abs() > 1e-6 * size) {
        let (i, distance) = off_plane(unit);
        return Err(invalid(
            format!("{path}[{i}]"),
            format!(
                "the corners are not coplanar: this one is {} off the plane of the other three (at most {}, 1e-6 of the quad's size, is allowed)",
                short(distance * extent),
                short(1e-6 * size * extent)
            ),
        ));
    }
    let turns_left = (0..4).all(|i| {
        let (p, q, r) = (unit[i], unit[(i + 1) % 4], unit[(i + 2) % 4]);
        (q - p).cross(r - q).dot(n) > 0.0
    });
    if !turns_left {
        return Err(invalid(
            path,
            "the corners must outline a convex quad, in order",
        ));
    }
    let [a, b, c, d] = corners;
    Ok(Plane::new(a, b, c, d))
}

/// `x` to 4 significant digits, in exponent notation only if it is very small or large.
fn short(x: Real) -> String {
    if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
        return format!("{x:.3e}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let fixed = format!("{x:.digits$}");
    match fixed.contains('.') {
        true => fixed.trim_end_matches('0').trim_end_matches('.').to_owned(),
        false => fixed,
    }
}

/// The corner of a quad that is not coplanar farthest from the plane of the other three, and
/// that distance: the corner a slip of one coordinate most likely moved. (Every corner is off
/// the plane of the others by the same volume over its triangle's area: the one over the
/// smallest triangle is the farthest.)
fn off_plane(corners: [Vec3; 4]) -> (usize, Real) {
    (0..4)
        .filter_map(|i| {
            let [p, q, r] = [1, 2, 3].map(|k| corners[(i + k) % 4]);
            let normal = (q - p).cross(r - p).try_normalize()?;
            Some((i, (corners[i] - p).dot(normal).abs()))
        })
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap_or((0, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mesh shape naming `path`, scaled by `scale`.
    fn mesh(path: &str, scale: Real) -> ShapeDef {
        ShapeDef::Mesh {
            path: path.into(),
            transform: TransformDef {
                scale,
                rotate: Some((Vec3::new(0.0, 1.0, 0.0), 30.0)),
                translate: Vec3::new(1.0, 2.0, -9.0),
            },
        }
    }

    #[test]
    fn objects_naming_one_mesh_file_share_one_load() {
        let dir = tempfile::tempdir().unwrap();
        let triangle = "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n";
        std::fs::write(dir.path().join("m.obj"), triangle).unwrap();
        std::fs::write(dir.path().join("other.obj"), triangle).unwrap();
        let mut meshes = Meshes::default();
        // `m.obj` three times, once by another spelling, and another file with the same text.
        let shapes: Vec<_> = ["m.obj", "./m.obj", "m.obj", "other.obj"]
            .iter()
            .enumerate()
            .map(|(k, path)| {
                let shape = mesh(path, 1.0 + k as Real);
                check_shape(&"objects[0].shape", shape, dir.path(), &mut meshes).unwrap()
            })
            .collect();
        assert_eq!(meshes.loaded.len(), 2, "one load per file");
        let m = meshes.loaded[&std::fs::canonicalize(dir.path().join("m.obj")).unwrap()].clone();
        // The cache's, the three objects' and this one.
        assert_eq!(Arc::strong_count(&m), 5);
        let again = meshes
            .load(
                "objects[9].shape.Mesh.path",
                "m.obj",
                &dir.path().join("m.obj"),
            )
            .unwrap();
        assert!(Arc::ptr_eq(&m, &again));
        // Each object has its own placement: the bounds differ though the triangles are one.
        let bounds: Vec<_> = shapes.iter().map(|s| s.shape.bounds()).collect();
        assert!(bounds[0] != bounds[1] && bounds[1] != bounds[2]);
        // A placement beyond the limits is refused for its object alone, the file still shared.
        let e = check_shape(
            &"objects[4].shape",
            mesh("m.obj", 1e150),
            dir.path(),
            &mut meshes,
        )
        .err()
        .unwrap();
        assert_eq!(e.path, "objects[4].shape.Mesh.path");
        assert!(e.message.contains("once moved"), "{}", e.message);
        assert_eq!(meshes.loaded.len(), 2);
    }
}
