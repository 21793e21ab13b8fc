//! The light buffer (Haines and Greenberg, "The Light Buffer: A Shadow-Testing Accelerator",
//! IEEE CG&A 6(9), 1986): a cube of directions around a light, each face a grid of cells that
//! list the objects seen from the light through the cell. A shadow ray only has to be tested
//! against the objects of the cell its direction falls in, and not against those farther from
//! the light than the point it starts from.

use super::footprint::{hull, Footprint, View};
use super::grid::{Layout, Outline};
use super::outlined::OutlinedGrid;
use crate::math::Aabb;
use crate::math::{spawn_offset, Real, Vec3};
use crate::scene::Object;
use crate::shape::Flat;

/// Cells along each side of a cube face.
const RESOLUTION: u32 = 32;

/// The shadow candidates around one light.
#[derive(Clone, Debug)]
pub struct LightBuffer {
    position: Vec3,
    /// Faces +x, −x, +y, −y, +z, −z, over face coordinates from −1 to 1. An array, so that
    /// the face index needs no bounds check.
    faces: [OutlinedGrid; 6],
    /// Per object, its least distance from the light (0 if the light is inside its box).
    min_distance: Vec<Real>,
    /// Per object, for a flat sheet the light is clearly off: its plane, facing the light.
    sheets: Vec<Option<Sheet>>,
}

/// The plane of a flat sheet as seen from a light: `(p − point) · normal` is positive on the
/// light's side.
#[derive(Clone, Copy, Debug)]
struct Sheet {
    point: Vec3,
    normal: Vec3,
}

/// The cube face a direction falls on (index into the faces), with the direction's components
/// along the face's depth axis and its two in-face axes, (axis + 1) % 3 and (axis + 2) % 3.
/// Picked by branches, not by indexing the vector with a computed axis, which costs a bounds
/// check per component on the shadow-ray path.
#[inline]
fn face_of(d: Vec3) -> (usize, [Real; 3]) {
    let a = d.abs();
    let (axis, components) = if a.x >= a.y && a.x >= a.z {
        (0, [d.x, d.y, d.z])
    } else if a.y >= a.z {
        (1, [d.y, d.z, d.x])
    } else {
        (2, [d.z, d.x, d.y])
    };
    (2 * axis + usize::from(components[0] < 0.0), components)
}

/// The number of candidates a shadow ray would find in its cell of a buffer at `position` over
/// objects with padded bounds `boxes`, estimated in O(N) from the balls around the boxes,
/// without projecting any outline. A shadow ray starts on some object, and lands in the cells
/// that object covers, so a cell is weighted by its count: the estimate is Σc² / Σc over the
/// cells, c being how many balls cover a cell. The plan builds a buffer only where this is
/// small ([`crate::accel::Plan`]): where it is large, the cells are crowded and their rays are
/// searched in the hierarchy anyway, and the outlines would cost set-up time and memory for
/// nothing.
pub fn expected_candidates(position: Vec3, boxes: &[Aabb]) -> Real {
    let n = RESOLUTION as usize;
    // Per face, a two-dimensional difference array: a ball adds 1 to a rectangle of cells in
    // O(1), and one prefix sum per face gives the counts.
    let mut diff = vec![0i64; 6 * (n + 1) * (n + 1)];
    let mut everywhere = 0i64;
    let cell = 2.0 / RESOLUTION as Real;
    for b in boxes {
        let centre = b.centroid();
        let radius = 0.5 * (b.max - b.min).length();
        let offset = centre - position;
        let distance = offset.length();
        // Within 45° of the light's view of the ball, treat it as seen everywhere.
        if distance.is_nan() || distance <= radius * std::f64::consts::SQRT_2 as Real {
            everywhere += 1;
            continue;
        }
        let (face, [depth, u, v]) = face_of(offset);
        let (u, v) = (u / depth.abs(), v / depth.abs());
        // A ball of angular radius α covers at most 2·tan α of face coordinate around its
        // centre's direction (the face's scale, sec² of the angle off its axis, is at most 2).
        let sine = radius / distance;
        let reach = 2.0 * sine / (1.0 - sine * sine).sqrt();
        let span = |c: Real| {
            let first = ((c - reach + 1.0) / cell)
                .floor()
                .clamp(0.0, n as Real - 1.0) as usize;
            let last = ((c + reach + 1.0) / cell)
                .floor()
                .clamp(0.0, n as Real - 1.0) as usize;
            (first, last + 1)
        };
        let ((u0, u1), (v0, v1)) = (span(u), span(v));
        let at = |i: usize, j: usize| face * (n + 1) * (n + 1) + j * (n + 1) + i;
        diff[at(u0, v0)] += 1;
        diff[at(u1, v0)] -= 1;
        diff[at(u0, v1)] -= 1;
        diff[at(u1, v1)] += 1;
    }
    let (mut sum, mut squares) = (0.0, 0.0);
    for face in diff.chunks_mut((n + 1) * (n + 1)) {
        for j in 0..n {
            for i in 0..n {
                let k = j * (n + 1) + i;
                let mut c = face[k];
                if i > 0 {
                    c += face[k - 1];
                }
                if j > 0 {
                    c += face[k - (n + 1)];
                }
                if i > 0 && j > 0 {
                    c -= face[k - (n + 1) - 1];
                }
                face[k] = c;
                let c = (c + everywhere) as Real;
                sum += c;
                squares += c * c;
            }
        }
    }
    if sum > 0.0 {
        squares / sum
    } else {
        0.0
    }
}

/// The view through cube face `face` ([`face_of`]) of a light at `position`.
fn face_view(position: Vec3, face: usize) -> View {
    let e = [Vec3::X, Vec3::Y, Vec3::Z];
    let axis = face / 2;
    let sign = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
    View {
        origin: position,
        axes: [e[(axis + 1) % 3], e[(axis + 2) % 3], sign * e[axis]],
        window: (1.0, 1.0),
    }
}

/// The plane of `object` facing a light at `position`, if it is a flat sheet the light is
/// clearly off.
fn sheet(position: Vec3, object: &Object) -> Option<Sheet> {
    let Flat { point, normal } = object.shape.flat()?;
    // The light must be well off the plane, so that where a shadow ray from the light's side
    // would meet the plane (past the light) is far beyond rounding.
    let side = (position - point).dot(normal);
    let clear = 1e3 * spawn_offset(position, 0.0);
    (side.abs() > clear).then(|| Sheet {
        point,
        normal: normal * side.signum(),
    })
}

impl LightBuffer {
    /// Builds the buffer of a light at `position` over `objects`, whose padded bounds are
    /// `boxes`. `spawn_slack` bounds how far a shadow ray's origin is lifted off its surface
    /// (the largest [`crate::math::spawn_offset`] in the scene): a shadow ray passes the light
    /// at most that far off, and the cells are widened for it.
    pub fn new(position: Vec3, objects: &[Object], boxes: &[Aabb], spawn_slack: Real) -> Self {
        let min_distance: Vec<Real> = boxes
            .iter()
            .map(|b| {
                (b.min - position)
                    .max(position - b.max)
                    .max(Vec3::ZERO)
                    .length()
            })
            .collect();
        let hulls: Vec<Vec<Vec3>> = objects.iter().map(|o| hull(&*o.shape, position)).collect();
        let faces = std::array::from_fn(|face| {
            let view = face_view(position, face);
            let outlines =
                (hulls.iter().zip(&min_distance).zip(objects)).map(|((hull, &distance), o)| {
                    let silhouette = o.shape.hull_is_silhouette();
                    if distance <= 0.0 {
                        return Outline {
                            footprint: Footprint::Everywhere,
                            margin: 0.0,
                            silhouette,
                        };
                    }
                    // A ray origin lifted by `spawn_slack` sees the object at most
                    // slack / distance radians off the direction from the light; a face
                    // coordinate moves at most twice as much.
                    Outline {
                        footprint: view.footprint(hull),
                        margin: 1e-9 + 4.0 * spawn_slack / distance,
                        silhouette,
                    }
                });
            let cell = 2.0 / RESOLUTION as Real;
            let layout = Layout {
                origin: [-1.0, -1.0],
                cell: [cell, cell],
                dims: (RESOLUTION, RESOLUTION),
            };
            // Crossings are asked of hit points, not of lifted ray origins: only rounding
            // needs a margin.
            OutlinedGrid::new(layout, outlines.collect(), 1e-9)
        });
        Self {
            position,
            faces,
            sheets: objects.iter().map(|o| sheet(position, o)).collect(),
            min_distance,
        }
    }

    /// The objects that may lie along direction `from_light` from the light, in object order.
    /// Its length does not matter.
    #[inline]
    pub fn candidates(&self, from_light: Vec3) -> &[u32] {
        let (face, [depth, u, v]) = face_of(from_light);
        let per_depth = 1.0 / depth.abs();
        self.faces[face].at(u * per_depth, v * per_depth)
    }

    /// Whether, seen from the light, some object's outline may pass between the points `at`
    /// (the hit points of neighbouring samples on one surface): then a shadow edge, however
    /// thin the shadow, may cross the surface between them. Points seen on different faces of
    /// the cube count as crossed. The outline of object `except`, if given, is not asked
    /// about (the surface the points lie on, when it cannot shadow itself there).
    pub fn outline_between(&self, at: &[Vec3; 4], except: Option<u32>) -> bool {
        let mut face = None;
        let (mut lo, mut hi) = ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]);
        for p in at {
            let d = *p - self.position;
            let (f, [depth, u, v]) = face_of(d);
            if face.is_some_and(|g| g != f) {
                return true;
            }
            face = Some(f);
            let uv = [u / depth.abs(), v / depth.abs()];
            lo = [lo[0].min(uv[0]), lo[1].min(uv[1])];
            hi = [hi[0].max(uv[0]), hi[1].max(uv[1])];
        }
        let Some(face) = face else {
            return false;
        };
        if !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite() && hi[1].is_finite()) {
            return true;
        }
        self.faces[face].outline_crosses((lo[0], hi[0]), (lo[1], hi[1]), except)
    }

    /// The least distance from the light to object `index`'s bounds.
    #[inline]
    pub fn min_distance(&self, index: usize) -> Real {
        self.min_distance[index]
    }

    /// Whether object `index` is a flat sheet that a shadow ray from `origin` to the light
    /// cannot cross: `origin` lies on the light's side of its plane by more than `lift`, its
    /// [`spawn_offset`] (far more than the rounding of that side's sign; the caller has it
    /// already). Both ends of the ray then lie on one side, and the sheet's own test would find
    /// the plane only past the light.
    #[inline]
    pub fn sheet_beside(&self, index: usize, origin: Vec3, lift: Real) -> bool {
        self.sheets[index].is_some_and(|s| (origin - s.point).dot(s.normal) > lift)
    }

    /// The bytes it takes, on the heap and in its box ([`crate::accel::Plan`] keeps it boxed):
    /// what the plan's budget of light buffers counts.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self
                .faces
                .iter()
                .map(OutlinedGrid::heap_bytes)
                .sum::<usize>()
            + std::mem::size_of::<Real>() * self.min_distance.capacity()
            + std::mem::size_of::<Option<Sheet>>() * self.sheets.capacity()
    }

    /// The mean number of candidates per cell, over all faces.
    pub fn mean_candidates(&self) -> Real {
        self.faces.iter().map(|f| f.mean_candidates()).sum::<Real>() / 6.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use crate::shape::{Plane, Sphere};

    fn boxes(objects: &[Object]) -> Vec<Aabb> {
        objects.iter().map(|o| o.shape.bounds().padded()).collect()
    }

    #[test]
    fn only_the_sphere_in_a_direction_is_listed() {
        let objects = vec![
            Object::new(
                Sphere::new(Vec3::new(0.0, -10.0, 0.0), 1.0),
                Material::default(),
            ),
            Object::new(
                Sphere::new(Vec3::new(10.0, 0.0, 0.0), 1.0),
                Material::default(),
            ),
        ];
        let buffer = LightBuffer::new(Vec3::ZERO, &objects, &boxes(&objects), 1e-9);
        assert_eq!(buffer.candidates(-Vec3::Y), &[0]);
        assert_eq!(buffer.candidates(Vec3::X), &[1]);
        assert!(buffer.candidates(Vec3::Z).is_empty());
        // Towards the rim of the first sphere: its silhouette is at asin(1/10) ≈ 5.74°.
        let inside = Vec3::new(0.0995, -1.0, 0.0).normalize();
        assert_eq!(buffer.candidates(inside), &[0]);
        assert!((buffer.min_distance(0) - 9.0).abs() < 1e-6);
    }

    #[test]
    fn a_sheet_shields_only_points_across_it_from_the_light() {
        // As the shadow loop asks: lifted by the origin's own spawn offset.
        let beside = |b: &LightBuffer, p: Vec3| b.sheet_beside(0, p, spawn_offset(p, 0.0));
        let floor = || {
            let c = [(-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)]
                .map(|(x, z)| Vec3::new(x, 0.0, z));
            Object::new(Plane::new(c[0], c[1], c[2], c[3]), Material::default())
        };
        let objects = vec![floor()];
        let buffer = LightBuffer::new(Vec3::new(0.0, 10.0, 0.0), &objects, &boxes(&objects), 1e-9);
        assert!(beside(&buffer, Vec3::new(1.0, 1.0, 1.0)));
        assert!(beside(&buffer, Vec3::new(100.0, 1e-6, 0.0)));
        assert!(!beside(&buffer, Vec3::new(1.0, -1.0, 1.0)));
        // On the plane (or within rounding of it) the sheet's own test must decide.
        assert!(!beside(&buffer, Vec3::new(1.0, 0.0, 1.0)));
        assert!(!beside(&buffer, Vec3::new(1.0, 1e-12, 1.0)));
        // A light in the sheet's plane: no side to trust.
        let level = LightBuffer::new(Vec3::new(20.0, 0.0, 0.0), &objects, &boxes(&objects), 1e-9);
        assert!(!beside(&level, Vec3::new(1.0, 1.0, 1.0)));
        // Not a sheet: a sphere is never skipped this way.
        let ball = vec![Object::new(
            Sphere::new(Vec3::ZERO, 1.0),
            Material::default(),
        )];
        let buffer = LightBuffer::new(Vec3::new(0.0, 10.0, 0.0), &ball, &boxes(&ball), 1e-9);
        assert!(!beside(&buffer, Vec3::new(0.0, 5.0, 0.0)));
    }

    #[test]
    fn the_estimate_counts_the_balls_a_shadow_ray_meets_in_its_cell() {
        let ball = |c: Vec3, r: Real| {
            Object::new(Sphere::new(c, r), Material::default())
                .shape
                .bounds()
                .padded()
        };
        // One small ball: every cell it covers lists it alone.
        let one = [ball(Vec3::new(0.0, 0.0, -50.0), 0.1)];
        assert!((expected_candidates(Vec3::ZERO, &one) - 1.0).abs() < 1e-12);
        // Ten in a row behind one another: a ray at them finds all ten.
        let row: Vec<Aabb> = (0..10)
            .map(|k| ball(Vec3::new(0.0, 0.0, -50.0 - 3.0 * k as Real), 0.1))
            .collect();
        assert!((expected_candidates(Vec3::ZERO, &row) - 10.0).abs() < 1e-12);
        // Ten spread over the faces: one each.
        let spread: Vec<Aabb> = (0..10)
            .map(|k| {
                let a = k as Real * 0.6;
                ball(50.0 * Vec3::new(a.cos(), a.sin(), 0.3 * a.cos()), 0.1)
            })
            .collect();
        assert!((expected_candidates(Vec3::ZERO, &spread) - 1.0).abs() < 1e-12);
        // A light inside a ball sees it in every cell.
        let shells: Vec<Aabb> = (1..=20).map(|k| ball(Vec3::ZERO, k as Real)).collect();
        assert!((expected_candidates(Vec3::ZERO, &shells) - 20.0).abs() < 1e-12);
    }

    #[test]
    fn a_light_inside_an_object_lists_it_everywhere() {
        let objects = vec![Object::new(
            Sphere::new(Vec3::ZERO, 5.0),
            Material::default(),
        )];
        let buffer = LightBuffer::new(Vec3::new(1.0, 0.0, 0.0), &objects, &boxes(&objects), 1e-9);
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Z] {
            assert_eq!(buffer.candidates(d), &[0]);
        }
    }
}
