//! Several parts in one task (the paper's §8: the state gains the part's
//! identity): `[[part]]` entries, `mirror = true` for a part that may come
//! flipped, and `tolerance_mm` for outlines within a tolerance of the
//! drawing.
//!
//! An *identity* is what the controller is told it holds: an entry, or an
//! entry's mirror image (named `NAME-mirror`). A *variant* is an outline
//! the planner plans with: the drawing of each identity and, with a
//! tolerance, a stated sample of outlines within it
//! ([`Catalog::tolerance_sample`]).

use super::{geometry, load, Part, PartSection};
use crate::source::{Source, TaskError};
use geometry::Vec2;
use rand::{Rng, SeedableRng};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::marker::PhantomData;
use std::path::Path;
use toml::Spanned;

/// Most bytes of an identity's name: the table stores names this wide.
pub const NAME_BYTES: usize = gwn_runtime::table::NAME_BYTES;

/// Most identities a task may name (a goal record's part is a `u8`, and
/// 0xFF means "not known").
pub const MAX_IDENTITIES: usize = 64;

/// Most planned variants per identity with a tolerance.
pub const MAX_SAMPLE: usize = 16;

/// `[part]` (one table) or `[[part]]` (an array of tables).
pub struct Entries<T>(Vec<Spanned<T>>, bool);

impl<T> Entries<T> {
    /// The entries; the single-table form gets the span `whole` (the
    /// `part` key's).
    pub fn into_vec(self, whole: std::ops::Range<usize>) -> Vec<Spanned<T>> {
        let Entries(v, single) = self;
        if single {
            v.into_iter()
                .map(|s| Spanned::new(whole.clone(), s.into_inner()))
                .collect()
        } else {
            v
        }
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Entries<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Entries<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "a [part] table or [[part]] entries")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                let one = T::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(Entries(vec![Spanned::new(0..0, one)], true))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut v = Vec::new();
                while let Some(e) = seq.next_element::<Spanned<T>>()? {
                    v.push(e);
                }
                Ok(Entries(v, false))
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

#[derive(Clone, Debug)]
pub struct Identity {
    pub name: String,
    /// The identity this one is the mirror image of.
    pub mirror_of: Option<usize>,
}

#[derive(Clone, Debug)]
pub struct Variant {
    pub identity: usize,
    pub part: Part,
    /// Whether the planner plans with it (false: held out for checking).
    pub planned: bool,
}

/// The parts a task names: identities and the outlines planned for each.
#[derive(Clone, Debug)]
pub struct Catalog {
    pub identities: Vec<Identity>,
    /// Each identity's drawing first, then its tolerance sample.
    pub variants: Vec<Variant>,
    /// Each identity's tolerance (mm; 0 for none) and whether its entry gave
    /// a centre of mass (variants then keep it).
    tolerances: Vec<(f64, Option<Vec2>)>,
}

/// The part reflected in the y axis (x -> -x), centre of mass too.
pub fn mirrored(p: &Part) -> Result<Part, String> {
    let flip = |v: &Vec2| Vec2::new(-v.x, v.y);
    let points = p.vertices.iter().map(flip).collect();
    Part::new(points, Some(flip(&p.center_of_mass)), None, |m| {
        plain_error(m)
    })
    .map_err(|e| e.message)
}

fn plain_error(m: String) -> TaskError {
    TaskError {
        file: "part".into(),
        line: 0,
        column: 0,
        message: m,
    }
}

/// Whether two parts' hulls about their centres of mass are the same up
/// to a rotation (within `1e-7` of their size): no tilt or squeeze can
/// then tell them apart.
pub fn congruent(a: &Part, b: &Part) -> bool {
    let rel = |p: &Part| -> Vec<Vec2> { p.hull.iter().map(|v| v - p.center_of_mass).collect() };
    let (pa, pb) = (rel(a), rel(b));
    if pa.len() != pb.len() {
        return false;
    }
    let size = pa.iter().chain(&pb).map(|v| v.norm()).fold(0.0, f64::max);
    let eps = 1e-7 * size.max(1e-9);
    let n = pa.len();
    (0..n).any(|k| {
        if (pa[0].norm() - pb[k].norm()).abs() > eps {
            return false;
        }
        let turn = pb[k].y.atan2(pb[k].x) - pa[0].y.atan2(pa[0].x);
        let (s, c) = turn.sin_cos();
        (0..n).all(|i| {
            let p = pa[i];
            let q = pb[(i + k) % n];
            (Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) - q).norm() <= eps
        })
    })
}

impl Catalog {
    /// Exactly one part: one entry, no mirror, no tolerance. Domains then
    /// plan as they did before several parts existed.
    pub fn single(&self) -> Option<&Part> {
        let one = self.identities.len() == 1 && self.variants.len() == 1;
        one.then(|| &self.variants[0].part)
    }

    /// The drawing of identity `i`.
    pub fn drawing(&self, i: usize) -> &Part {
        &self
            .variants
            .iter()
            .find(|v| v.identity == i)
            .expect("every identity has its drawing")
            .part
    }

    /// Why identities cannot be told apart, in the parts' own terms: two
    /// of them are congruent. `None` when no two are.
    pub fn confusable(&self) -> Option<String> {
        let n = self.identities.len();
        for i in 0..n {
            for j in i + 1..n {
                if !congruent(self.drawing(i), self.drawing(j)) {
                    continue;
                }
                let (a, b) = (&self.identities[i], &self.identities[j]);
                return Some(if b.mirror_of == Some(i) {
                    format!(
                        "part \"{}\" is its own mirror image (it has an axis of symmetry), so \"{}\" is the same shape and nothing tells them apart",
                        a.name, b.name
                    )
                } else {
                    format!(
                        "parts \"{}\" and \"{}\" have the same outline up to rotation, so nothing tells them apart",
                        a.name, b.name
                    )
                });
            }
        }
        None
    }

    /// The tolerance (mm) of identity `i`'s entry; 0 without one.
    pub fn tolerance(&self, i: usize) -> f64 {
        self.tolerances[i].0
    }

    /// The outlines planned for a tolerance `t`: the drawing, and each
    /// vertex moved by `t` towards and away from the centre of mass, the
    /// others staying put (`2n` outlines; a seeded sample of
    /// [`MAX_SAMPLE`] of them for larger parts). Plans are proven for
    /// these, and checked on [`Catalog::held_out`] outlines.
    pub fn tolerance_sample(drawing: &Part, t: f64, com: Option<Vec2>) -> Vec<Part> {
        let n = drawing.vertices.len();
        let mut moves: Vec<(usize, f64)> = (0..n).flat_map(|i| [(i, t), (i, -t)]).collect();
        if moves.len() > MAX_SAMPLE {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
            for k in 0..MAX_SAMPLE {
                let j = rng.random_range(k..moves.len());
                moves.swap(k, j);
            }
            moves.truncate(MAX_SAMPLE);
        }
        moves
            .into_iter()
            .filter_map(|(i, d)| {
                let mut v = drawing.vertices.clone();
                let r = v[i] - drawing.center_of_mass;
                let len = r.norm();
                if len <= d.abs() {
                    return None;
                }
                v[i] += r * (d / len);
                Part::new(v, com, None, plain_error).ok()
            })
            .collect()
    }

    /// `count` outlines of identity `i` drawn at random within its
    /// tolerance (each vertex moved uniformly within a disc of that
    /// radius), never those planned with; empty without a tolerance.
    pub fn held_out(&self, i: usize, count: usize, seed: u64) -> Vec<Part> {
        let (t, com) = self.tolerances[i];
        if t <= 0.0 {
            return Vec::new();
        }
        let drawing = self.drawing(i);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6a09_e667);
        let mut out = Vec::new();
        for _ in 0..count.saturating_mul(4) {
            if out.len() == count {
                break;
            }
            let v = drawing
                .vertices
                .iter()
                .map(|p| {
                    let r = t * rng.random::<f64>().sqrt();
                    let a = rng.random_range(0.0..std::f64::consts::TAU);
                    p + Vec2::new(r * a.cos(), r * a.sin())
                })
                .collect();
            if let Ok(p) = Part::new(v, com, None, plain_error) {
                out.push(p);
            }
        }
        out
    }
}

/// Entry `k`'s name: given, 1 to [`NAME_BYTES`] bytes (room left for
/// `-mirror`), and not taken; "part" for a lone unnamed entry.
fn entry_name(
    src: &Source,
    e: &Spanned<PartSection>,
    k: usize,
    several: bool,
    taken: &[Identity],
) -> Result<String, TaskError> {
    let s = e.get_ref();
    Ok(match &s.name {
        Some(n) => {
            let text = n.get_ref().trim();
            let longest = NAME_BYTES - if s.mirror_flag() { 7 } else { 0 };
            if text.is_empty() || text.len() > longest {
                return Err(src.error(
                    n.span(),
                    format!(
                        "part.name \"{}\" must be 1 to {longest} bytes{}",
                        n.get_ref(),
                        if s.mirror_flag() {
                            " (its mirror is named NAME-mirror)"
                        } else {
                            ""
                        }
                    ),
                ));
            }
            if taken.iter().any(|i| i.name == text) {
                return Err(src.error(
                    n.span(),
                    format!("part.name \"{text}\" is given twice; names must differ"),
                ));
            }
            text.to_string()
        }
        None if several => {
            return Err(src.error(
                e.span(),
                format!(
                    "[[part]] entry {} needs a name: with several parts, each has a name = \"...\"",
                    k + 1
                ),
            ))
        }
        None => "part".to_string(),
    })
}

/// A mirror's name may be an entry's own (`[[part]] name = "J-mirror"`):
/// refused at that entry's name.
fn distinct(
    src: &Source,
    entries: &[Spanned<PartSection>],
    identities: &[Identity],
) -> Result<(), TaskError> {
    for (i, a) in identities.iter().enumerate() {
        if let Some(b) = identities[..i].iter().find(|b| b.name == a.name) {
            let span = entries
                .iter()
                .filter_map(|e| e.get_ref().name.as_ref())
                .find(|n| n.get_ref().trim() == a.name)
                .map_or(0..0, |n| n.span());
            let mirror = if a.mirror_of.is_some() { a } else { b };
            return Err(src.error(
                span,
                format!(
                    "part.name \"{}\" is also the name of part \"{}\"'s mirror image; names must differ",
                    a.name,
                    mirror.mirror_of.map_or("?", |m| identities[m].name.as_str())
                ),
            ));
        }
    }
    Ok(())
}

/// Loads every entry: names (required and distinct when there are
/// several), mirrors and tolerance samples.
pub fn load_all(
    src: &Source,
    entries: &[Spanned<PartSection>],
    dir: &Path,
) -> Result<Catalog, TaskError> {
    if entries.is_empty() {
        return Err(src.error(0..0, "the task needs a [part] or at least one [[part]]"));
    }
    let several = entries.len() > 1;
    let mut identities: Vec<Identity> = Vec::new();
    let mut variants = Vec::new();
    let mut tolerances = Vec::new();
    for (k, e) in entries.iter().enumerate() {
        let s = e.get_ref();
        let name = entry_name(src, e, k, several, &identities)?;
        let part = load(src, e, dir)?;
        let tolerance = match &s.tolerance_mm {
            Some(t) => crate::ranges::PART_TOLERANCE_MM.check(src, t)?,
            None => 0.0,
        };
        let com = s
            .center_of_mass
            .as_ref()
            .map(|c| Vec2::new(c.get_ref().0[0], c.get_ref().0[1]))
            .map(|_| part.center_of_mass);
        let mut add = |name: String, mirror_of: Option<usize>, drawing: Part| {
            let id = identities.len();
            identities.push(Identity { name, mirror_of });
            let com = com.map(|_| drawing.center_of_mass);
            let sample = if tolerance > 0.0 {
                Catalog::tolerance_sample(&drawing, tolerance, com)
            } else {
                Vec::new()
            };
            variants.push(Variant {
                identity: id,
                part: drawing,
                planned: true,
            });
            variants.extend(sample.into_iter().map(|part| Variant {
                identity: id,
                part,
                planned: true,
            }));
            tolerances.push((tolerance, com));
            id
        };
        let mirror = s.mirror_flag().then(|| mirrored(&part));
        let id = add(name.clone(), None, part);
        if let Some(m) = mirror {
            let m = m.map_err(|msg| {
                src.error(
                    e.span(),
                    format!("the mirror image of part \"{name}\" is not a valid part: {msg}"),
                )
            })?;
            add(format!("{name}-mirror"), Some(id), m);
        }
        if identities.len() > MAX_IDENTITIES {
            return Err(src.error(
                e.span(),
                format!("at most {MAX_IDENTITIES} parts (mirrors included) fit one task"),
            ));
        }
    }
    distinct(src, entries, &identities)?;
    Ok(Catalog {
        identities,
        variants,
        tolerances,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(points: &[[f64; 2]]) -> Part {
        let v = points.iter().map(|p| Vec2::new(p[0], p[1])).collect();
        Part::new(v, None, None, plain_error).unwrap()
    }

    fn l_shape() -> Part {
        part(&[
            [0., 0.],
            [50., 0.],
            [50., 6.],
            [6., 6.],
            [6., 20.],
            [0., 20.],
        ])
    }

    #[test]
    fn a_turned_copy_is_congruent_and_an_l_is_not_its_mirror() {
        let l = l_shape();
        let turned = part(&[
            [0., 0.],
            [0., 50.],
            [-6., 50.],
            [-6., 6.],
            [-20., 6.],
            [-20., 0.],
        ]);
        assert!(congruent(&l, &turned));
        let m = mirrored(&l).unwrap();
        assert!(!congruent(&l, &m));
        // An isosceles triangle is its own mirror image.
        let iso = part(&[[0., 0.], [40., 0.], [20., 30.]]);
        assert!(congruent(&iso, &mirrored(&iso).unwrap()));
        let square = part(&[[0., 0.], [10., 0.], [10., 10.], [0., 10.]]);
        assert!(!congruent(&iso, &square));
    }

    #[test]
    fn tolerance_samples_stay_within_the_tolerance_and_differ_from_the_drawing() {
        let l = l_shape();
        let sample = Catalog::tolerance_sample(&l, 0.5, None);
        assert_eq!(sample.len(), 12);
        // A part is kept relative to its first vertex: some translation
        // leaves all but one vertex where the drawing has them.
        for s in &sample {
            let one_moved = (0..l.vertices.len()).any(|j| {
                let shift = l.vertices[j] - s.vertices[j];
                let moved: Vec<f64> = s
                    .vertices
                    .iter()
                    .zip(&l.vertices)
                    .map(|(a, b)| (a + shift - b).norm())
                    .collect();
                let far = moved.iter().cloned().fold(0.0, f64::max);
                (far - 0.5).abs() < 1e-9 && moved.iter().filter(|d| **d > 1e-9).count() == 1
            });
            assert!(one_moved, "{:?}", s.vertices);
        }
    }

    #[derive(Deserialize)]
    struct File {
        part: Spanned<Entries<PartSection>>,
    }

    fn catalog(text: &str) -> Result<Catalog, TaskError> {
        let src = Source {
            file: Path::new("t.toml"),
            text,
            limit: 1 << 20,
            deadline: None,
        };
        let f: File = src.parse()?;
        let span = f.part.span();
        load_all(&src, &f.part.into_inner().into_vec(span), Path::new("."))
    }

    #[test]
    fn one_part_several_parts_and_mirrors_load_with_their_names() {
        let one = catalog("[part]\nvertices = [[0,0],[40,0],[10,25]]\n").unwrap();
        assert!(one.single().is_some());
        assert_eq!(one.identities[0].name, "part");
        let j = "[part]\nname = \"J\"\nmirror = true\nvertices = [[0,0],[50,0],[50,6],[6,6],[6,20],[0,20]]\n";
        let c = catalog(j).unwrap();
        assert!(c.single().is_none());
        let names: Vec<&str> = c.identities.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["J", "J-mirror"]);
        assert_eq!(c.identities[1].mirror_of, Some(0));
        assert_eq!(c.confusable(), None);
        let many = "[[part]]\nname = \"a\"\nvertices = [[0,0],[40,0],[10,25]]\n\
                    [[part]]\nname = \"b\"\nvertices = [[0,0],[10,0],[10,10],[0,10]]\n";
        let c = catalog(many).unwrap();
        assert_eq!(c.identities.len(), 2);
        assert_eq!(c.variants.len(), 2);
    }

    #[test]
    fn unnamed_repeated_and_confusable_parts_are_refused_with_the_line() {
        let unnamed = "[[part]]\nname = \"a\"\nvertices = [[0,0],[40,0],[10,25]]\n\
                       [[part]]\nvertices = [[0,0],[10,0],[10,10],[0,10]]\n";
        let e = catalog(unnamed).unwrap_err();
        assert_eq!(e.line, 4, "{e}");
        assert!(e.message.contains("entry 2 needs a name"), "{e}");
        let twice = "[[part]]\nname = \"a\"\nvertices = [[0,0],[40,0],[10,25]]\n\
                     [[part]]\nname = \"a\"\nvertices = [[0,0],[10,0],[10,10],[0,10]]\n";
        let e = catalog(twice).unwrap_err();
        assert_eq!(e.line, 5, "{e}");
        let clash = "[[part]]\nname = \"a-mirror\"\nvertices = [[0,0],[40,0],[10,25]]\n\
                     [[part]]\nname = \"a\"\nmirror = true\nvertices = [[0,0],[50,0],[50,6],[6,6],[6,20],[0,20]]\n";
        let e = catalog(clash).unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        assert!(e.message.contains("part \"a\"'s mirror image"), "{e}");
        let iso = "[part]\nname = \"iso\"\nmirror = true\nvertices = [[0,0],[40,0],[20,30]]\n";
        let why = catalog(iso).unwrap().confusable().unwrap();
        assert!(why.contains("\"iso\" is its own mirror image"), "{why}");
        let bad = "[part]\ntolerance_mm = -1\nvertices = [[0,0],[40,0],[20,30]]\n";
        let e = catalog(bad).unwrap_err();
        assert!(e.message.contains("part.tolerance_mm"), "{e}");
        assert_eq!(e.line, 2);
    }
}
