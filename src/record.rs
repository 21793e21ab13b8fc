//! What an image records about the render that made it: the whole image's size, the region it
//! holds, the scene's digest, N and every setting that changes a pixel. It travels in the PNG
//! as a text chunk ([`KEYWORD`]), so that assembly ([`crate::assemble`]) can tell the tiles of
//! one render from a stray tile of another, and `--skip-existing` can tell a finished output
//! from a stale one.
//!
//! Settings that do not change a pixel (threads, the order lines are rendered in) are left
//! out: tiles rendered with any of them assemble into the same image.

use crate::math::Real;
use crate::region::Region;
use crate::render::{Lanes, RenderSettings};
use crate::sample::Pattern;
use crate::texture::TextureFilter;
use clap::ValueEnum;

/// The PNG text chunk's keyword.
pub const KEYWORD: &str = "whitted-render";

/// One render, as an output image records it.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The version of whitted that rendered it: another version may render other pixels.
    pub version: String,
    /// The whole image's width and height.
    pub size: (u32, u32),
    /// The pixels this image holds.
    pub region: Region,
    /// N.
    pub n: u32,
    /// The adaptive threshold, if sampled adaptively.
    pub adaptive: Option<Real>,
    /// The sample pattern.
    pub pattern: Pattern,
    /// The texture filter.
    pub texture_filter: TextureFilter,
    /// Whether the first bounce ran in f32 lanes where the scene allows ([`Lanes`]: `auto` and
    /// `portable` give the same pixels, `off` others within f32's rounding).
    pub lanes: bool,
    /// The frame of the scene's camera path, if one was rendered.
    pub frame: Option<u32>,
    /// The scene's digest ([`SceneDigest`]).
    pub scene: u64,
}

/// Why a record's text could not be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct RecordError(String);

impl Record {
    /// The record of a render of `settings` over `region`, of `frame` (if any) of the scene
    /// whose digest is `scene`, sampled adaptively with `adaptive` if given.
    pub fn new(
        settings: &RenderSettings,
        region: Region,
        adaptive: Option<Real>,
        frame: Option<u32>,
        scene: u64,
    ) -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").to_string(),
            size: (settings.width, settings.height),
            region,
            n: settings.n,
            adaptive,
            pattern: settings.pattern,
            texture_filter: settings.texture_filter,
            lanes: settings.lanes != Lanes::Off,
            frame,
            scene,
        }
    }

    /// Whether `other` is another part of the same render: everything but the region agrees.
    pub fn same_render(&self, other: &Self) -> bool {
        Self {
            region: other.region,
            ..self.clone()
        } == *other
    }

    /// The first field in which `other` differs from this record's render, as
    /// `name: this vs other`, if any does (the region aside).
    pub fn difference(&self, other: &Self) -> Option<String> {
        let (mine, theirs) = (self.fields(), other.fields());
        mine.iter()
            .zip(&theirs)
            .find(|((key, a), (_, b))| *key != "region" && a != b)
            .map(|((key, a), (_, b))| format!("{key} {a} vs {b}"))
    }

    /// The record with `region` in place of its own.
    pub fn with_region(&self, region: Region) -> Self {
        Self {
            region,
            ..self.clone()
        }
    }

    /// The fields as (key, value) text, in the order the text chunk gives them.
    fn fields(&self) -> Vec<(&'static str, String)> {
        let or_none = |v: Option<String>| v.unwrap_or_else(|| "none".to_string());
        vec![
            ("whitted", self.version.clone()),
            ("size", format!("{}x{}", self.size.0, self.size.1)),
            ("region", self.region.to_string()),
            ("n", self.n.to_string()),
            ("adaptive", or_none(self.adaptive.map(|t| t.to_string()))),
            ("pattern", self.pattern.name().to_string()),
            ("texture-filter", self.texture_filter.name().to_string()),
            ("lanes", if self.lanes { "on" } else { "off" }.to_string()),
            ("frame", or_none(self.frame.map(|f| f.to_string()))),
            ("scene", format!("{:016x}", self.scene)),
        ]
    }

    /// The record as the text chunk holds it: `key=value` fields separated by spaces.
    pub fn to_text(&self) -> String {
        let fields: Vec<String> = self
            .fields()
            .into_iter()
            .map(|(key, value)| format!("{key}={value}"))
            .collect();
        fields.join(" ")
    }

    /// Reads [`Self::to_text`]'s text back.
    pub fn parse(text: &str) -> Result<Self, RecordError> {
        let err = |why: String| RecordError(why);
        let mut values = std::collections::HashMap::new();
        for field in text.split_whitespace() {
            let (key, value) = field
                .split_once('=')
                .ok_or_else(|| err(format!("'{field}' is not key=value")))?;
            values.insert(key, value);
        }
        let get = |key: &str| {
            values
                .get(key)
                .copied()
                .ok_or_else(|| err(format!("no {key}")))
        };
        let bad = |key: &str, value: &str| err(format!("{key}: '{value}' cannot be read"));
        let number = |key: &str| -> Result<u32, RecordError> {
            let v = get(key)?;
            v.parse().map_err(|_| bad(key, v))
        };
        let optional = |key: &str| -> Result<Option<&str>, RecordError> {
            get(key).map(|v| (v != "none").then_some(v))
        };
        let size = get("size")?;
        let (w, h) = size
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .ok_or_else(|| bad("size", size))?;
        let region = get("region")?;
        let region =
            Region::parse_pixels(region, (w, h)).map_err(|e| bad("region", &e.to_string()))?;
        let adaptive = match optional("adaptive")? {
            None => None,
            Some(v) => Some(v.parse::<Real>().map_err(|_| bad("adaptive", v))?),
        };
        let pattern = get("pattern")?;
        let pattern = Pattern::from_str(pattern, false).map_err(|_| bad("pattern", pattern))?;
        let filter = get("texture-filter")?;
        let texture_filter =
            TextureFilter::from_str(filter, false).map_err(|_| bad("texture-filter", filter))?;
        let lanes = match get("lanes")? {
            "on" => true,
            "off" => false,
            other => return Err(bad("lanes", other)),
        };
        let frame = match optional("frame")? {
            None => None,
            Some(v) => Some(v.parse().map_err(|_| bad("frame", v))?),
        };
        let scene = get("scene")?;
        let scene = u64::from_str_radix(scene, 16).map_err(|_| bad("scene", scene))?;
        Ok(Self {
            version: get("whitted")?.to_string(),
            size: (w, h),
            region,
            n: number("n")?,
            adaptive,
            pattern,
            texture_filter,
            lanes,
            frame,
            scene,
        })
    }
}

/// A digest of the bytes a scene was read from: the scene text, then each mesh and texture
/// file, so that tiles rendered on machines that keep the scene at different paths still agree,
/// and a tile of an edited scene does not. FNV-1a, 64 bits (Fowler, Noll and Vo): not a
/// cryptographic hash, but a changed file is told from the old one with odds of 2⁻⁶⁴.
#[derive(Clone, Copy, Debug)]
pub struct SceneDigest(u64);

impl Default for SceneDigest {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl SceneDigest {
    /// Adds one input, its length first, so that moving bytes from one file to the next
    /// changes the digest.
    pub fn add(&mut self, bytes: &[u8]) {
        for &b in (bytes.len() as u64).to_le_bytes().iter().chain(bytes) {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The digest so far.
    pub fn value(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record() -> Record {
        let settings = RenderSettings {
            width: 640,
            height: 480,
            n: 4,
            pattern: Pattern::Sobol,
            ..RenderSettings::default()
        };
        let region = Region::parse_pixels("10,20,30,40", (640, 480)).unwrap();
        Record::new(
            &settings,
            region,
            Some(0.02),
            Some(7),
            0x0123_4567_89ab_cdef,
        )
    }

    #[test]
    fn the_text_reads_back() {
        let r = record();
        let text = r.to_text();
        assert!(
            text.contains("size=640x480 region=10,20,30,40 n=4 adaptive=0.02"),
            "{text}"
        );
        assert!(text.ends_with("frame=7 scene=0123456789abcdef"), "{text}");
        assert_eq!(Record::parse(&text).unwrap(), r);
        let plain = Record {
            adaptive: None,
            frame: None,
            ..r
        };
        assert_eq!(Record::parse(&plain.to_text()).unwrap(), plain);
    }

    #[test]
    fn a_record_tells_another_render_and_says_how() {
        let r = record();
        let tile = r.with_region(Region::whole((640, 480)));
        assert!(r.same_render(&tile));
        assert_eq!(r.difference(&tile), None);
        let other = Record { n: 2, ..r.clone() };
        assert!(!r.same_render(&other));
        assert_eq!(r.difference(&other).as_deref(), Some("n 4 vs 2"));
        let edited = Record {
            scene: 1,
            ..r.clone()
        };
        assert_eq!(
            r.difference(&edited).as_deref(),
            Some("scene 0123456789abcdef vs 0000000000000001")
        );
    }

    #[test]
    fn bad_text_is_an_error() {
        for bad in [
            "",
            "size=1x1",
            "nonsense",
            &record().to_text().replace("n=4", "n=four"),
        ] {
            assert!(Record::parse(bad).is_err(), "{bad}");
        }
        let outside = record()
            .to_text()
            .replace("region=10,20,30,40", "region=0,641,0,1");
        assert!(Record::parse(&outside).is_err());
    }

    #[test]
    fn the_digest_sees_every_byte_and_where_files_split() {
        let digest = |parts: &[&[u8]]| {
            let mut d = SceneDigest::default();
            parts.iter().for_each(|p| d.add(p));
            d.value()
        };
        assert_eq!(digest(&[b"abc"]), digest(&[b"abc"]));
        assert_ne!(digest(&[b"abc"]), digest(&[b"abd"]));
        assert_ne!(digest(&[b"ab", b"c"]), digest(&[b"a", b"bc"]));
    }
}
