//! Triangle meshes from Wavefront OBJ files, read with `tobj`: what a scene's
//! `Mesh(path: ...)` loads ([`crate::shape::Mesh`]). Polygons are split into triangles, and
//! vertex normals and texture coordinates are each kept when every corner has one.
//!
//! A file is [`read`] once into [`MeshData`], in its own coordinates, and [`place`]d once for
//! each object that names it; [`load`] does both.

use crate::math::{Real, Similarity, Vec3};
use crate::shape::{Mesh, MeshData, Shape};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::sync::Arc;

/// Why an OBJ file gave no mesh; shown after the file's name (and line, where known).
#[derive(Debug, thiserror::Error)]
pub enum ObjError {
    /// The file could not be opened or read.
    #[error("{file}: {source}")]
    Read {
        /// The OBJ file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// A line the OBJ parser refused.
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// The OBJ file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong, in the parser's words.
        message: String,
    },
    /// The file parsed but is not a usable mesh.
    #[error("{file}: {message}")]
    Invalid {
        /// The OBJ file.
        file: String,
        /// What is wrong.
        message: String,
    },
}

/// A reader that counts the lines the parser has taken, so that the parser's error, which
/// names no line, can be placed: it stops at the line it refuses.
struct Counted<R> {
    inner: R,
    newlines: usize,
}

impl<R: std::io::Read> std::io::Read for Counted<BufReader<R>> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.newlines += buf[..n].iter().filter(|&&b| b == b'\n').count();
        Ok(n)
    }
}

impl<R: std::io::Read> BufRead for Counted<BufReader<R>> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }

    fn consume(&mut self, amount: usize) {
        let taken = &self.inner.buffer()[..amount];
        self.newlines += taken.iter().filter(|&&b| b == b'\n').count();
        self.inner.consume(amount);
    }
}

/// The line of the first face that names a vertex the file does not have (tobj checks the
/// indices after it has read them all, so its stopping place says nothing there).
fn first_face_out_of_bounds(text: &str) -> Option<usize> {
    let mut vertices: i64 = 0;
    let total = text
        .lines()
        .filter(|l| l.split_whitespace().next() == Some("v"))
        .count() as i64;
    for (k, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => vertices += 1,
            Some("f") => {
                let bad = words.any(|corner| {
                    let index = corner.split('/').next().and_then(|i| i.parse::<i64>().ok());
                    match index {
                        Some(i) if i > 0 => i > total,
                        Some(i) if i < 0 => -i > vertices,
                        _ => true,
                    }
                });
                if bad {
                    return Some(k + 1);
                }
            }
            _ => {}
        }
    }
    None
}

/// The words for tobj's error.
fn describe(e: tobj::LoadError) -> &'static str {
    use tobj::LoadError as E;
    match e {
        E::PositionParseError => "cannot read a vertex position (`v x y z`)",
        E::NormalParseError => "cannot read a vertex normal (`vn x y z`)",
        E::TexcoordParseError => "cannot read a texture coordinate (`vt u v`)",
        E::FaceParseError => "cannot read a face (`f a b c`, 1-based vertex indices)",
        E::InvalidPolygon => "a face has fewer than three corners",
        E::FaceVertexOutOfBounds => "a face names a vertex the file does not have",
        E::FaceNormalOutOfBounds => "a face names a normal the file does not have",
        E::FaceTexCoordOutOfBounds => "a face names a texture coordinate the file does not have",
        E::UnrecognizedCharacter => "unrecognized character",
        E::InvalidObjectName => "an object or group has no name",
        _ => "not a valid OBJ file",
    }
}

/// Vector `i` of tobj's flat x, y, z array.
fn vertex(xyz: &[f64], i: u32) -> Vec3 {
    let k = 3 * i as usize;
    Vec3::new(xyz[k] as Real, xyz[k + 1] as Real, xyz[k + 2] as Real)
}

/// Loads the OBJ file at `path` as one mesh placed by `transform` ([`read`], then [`place`]).
pub fn load(path: &Path, transform: &Similarity, max_magnitude: Real) -> Result<Mesh, ObjError> {
    place(
        path,
        Arc::new(read(path, max_magnitude)?),
        transform,
        max_magnitude,
    )
}

/// `data`, read from `path`, placed in the world by `transform`; `max_magnitude` bounds every
/// coordinate of its triangles once moved, as it bounds them in the file ([`read`]). The
/// largest of them is one of the placed bounds' faces, so the bounds alone tell.
pub fn place(
    path: &Path,
    data: Arc<MeshData>,
    transform: &Similarity,
    max_magnitude: Real,
) -> Result<Mesh, ObjError> {
    let mesh = Mesh::placed(data, transform);
    let bounds = mesh.bounds();
    let mut coordinates = bounds
        .min
        .to_array()
        .into_iter()
        .chain(bounds.max.to_array());
    match coordinates.find(|c| !c.is_finite() || c.abs() > max_magnitude) {
        None => Ok(mesh),
        Some(bad) => Err(ObjError::Invalid {
            file: path.display().to_string(),
            message: format!(
                "a vertex coordinate is {bad:e} once moved: coordinates must be finite and at most {max_magnitude:e} in size"
            ),
        }),
    }
}

/// Reads the OBJ file at `path` as one mesh (every object and group in it), in the file's
/// coordinates, each of which `max_magnitude` bounds: the triangles are met in these
/// coordinates, so their products must stay finite as the world's must ([`place`]).
pub fn read(path: &Path, max_magnitude: Real) -> Result<MeshData, ObjError> {
    let file = path.display().to_string();
    let read = |source| ObjError::Read {
        file: file.clone(),
        source,
    };
    let text = super::input::read_file(path, super::input::max_input_bytes()).map_err(read)?;
    let mut reader = Counted {
        inner: BufReader::new(text.as_bytes()),
        newlines: 0,
    };
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials (`mtllib`) are the scene file's business: none are read.
    let loaded = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    });
    let models = match loaded {
        Ok((models, _)) => models,
        Err(e) => {
            let line = match e {
                tobj::LoadError::FaceVertexOutOfBounds => first_face_out_of_bounds(&text),
                // The refused line was taken whole, its newline with it, unless it is the
                // last and has none.
                _ => Some(reader.newlines.max(1).min(text.lines().count().max(1))),
            };
            return Err(match line {
                Some(line) => ObjError::Syntax {
                    file,
                    line,
                    message: describe(e).into(),
                },
                None => ObjError::Invalid {
                    file,
                    message: describe(e).into(),
                },
            });
        }
    };
    let invalid = |message: String| ObjError::Invalid {
        file: file.clone(),
        message,
    };
    let mut triangles = Vec::new();
    let mut normals = Vec::new();
    let mut smooth = true;
    let mut uvs = Vec::new();
    let mut textured = true;
    for model in &models {
        let m = &model.mesh;
        let point = |i: u32| vertex(&m.positions, i);
        let has_normals = m.normals.len() == m.positions.len();
        smooth &= has_normals;
        let has_uvs = m.texcoords.len() / 2 == m.positions.len() / 3 && !m.positions.is_empty();
        textured &= has_uvs;
        for corners in m.indices.chunks_exact(3) {
            let t = [point(corners[0]), point(corners[1]), point(corners[2])];
            if let Some(bad) = t
                .iter()
                .flat_map(|p| p.to_array())
                .find(|c| !c.is_finite() || c.abs() > max_magnitude)
            {
                return Err(invalid(format!(
                    "a vertex coordinate is {bad:e} in the file: coordinates must be finite and at most {max_magnitude:e} in size, in the file and once moved"
                )));
            }
            triangles.push(t);
            if has_normals {
                let normal = |i: u32| vertex(&m.normals, i);
                normals.push([normal(corners[0]), normal(corners[1]), normal(corners[2])]);
            }
            if has_uvs {
                // OBJ's v runs up the image (OpenGL's convention); a texture's runs down.
                let uv = |i: u32| {
                    let k = 2 * i as usize;
                    [m.texcoords[k] as Real, 1.0 - m.texcoords[k + 1] as Real]
                };
                uvs.push([uv(corners[0]), uv(corners[1]), uv(corners[2])]);
            }
        }
    }
    if let Some(bad) = uvs.iter().flatten().flatten().find(|c| !c.is_finite()) {
        return Err(invalid(format!(
            "a texture coordinate (vt) is {bad}: it must be finite"
        )));
    }
    MeshData::new(
        triangles,
        smooth.then_some(normals),
        textured.then_some(uvs),
    )
    .map_err(|e| invalid(format!("the mesh {e}")))
}
