//! A span-aware reader over the parsed TOML document: typed getters that turn
//! every unknown key, wrong type, missing key or out-of-range number into a
//! [`ScenarioError`] naming the file, the line, the column and the dotted key.

use std::ops::Range;

use glam::DVec3;
use toml::de::{DeArray, DeTable, DeValue};
use toml::Spanned;

use crate::error::{line_column, ScenarioError};

/// The text being read and the name to put in messages.
pub(crate) struct Source<'s> {
    pub text: &'s str,
    pub file: &'s str,
}

impl Source<'_> {
    /// An error at the start of `span`.
    pub fn error(
        &self,
        span: &Range<usize>,
        key: &str,
        message: impl Into<String>,
    ) -> ScenarioError {
        let (line, column) = line_column(self.text, span.start);
        ScenarioError {
            file: self.file.to_string(),
            line,
            column,
            key: key.to_string(),
            message: message.into(),
        }
    }

    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        line_column(self.text, offset).0
    }
}

/// What a number must satisfy.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Bound {
    /// Any finite number.
    Any,
    /// A probability, in [0, 1].
    Probability,
    /// In [lo, hi].
    Closed(f64, f64),
    /// In (lo, hi].
    OpenClosed(f64, f64),
    /// In (lo, hi).
    Open(f64, f64),
    /// In (0, hi].
    PositiveMax(f64),
    /// In [0, hi].
    NonNegativeMax(f64),
}

/// Where the bounds of every key are written down, for messages.
const BOUNDS_DOC: &str = "docs/scenario-bounds.md";

/// The unit of a dotted key, from its suffix (`drone.radius_m` -> " m"), with a leading space.
pub(crate) fn unit_of(key: &str) -> &'static str {
    let name = key.rsplit('.').next().unwrap_or(key);
    let name = name.split('[').next().unwrap_or(name);
    const UNITS: &[(&str, &str)] = &[
        ("_mps2", " m/s²"),
        ("_mps", " m/s"),
        ("_hz", " Hz"),
        ("_deg", " deg"),
        ("_m", " m"),
        ("_s", " s"),
    ];
    UNITS
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

/// `x` as a message shows it: plainly where that is short, else in
/// scientific notation (`1e308`, `1e-9`), never hundreds of digits.
pub(crate) fn shown_number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e9).contains(&a) || !a.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

impl Bound {
    /// `None` when `x` is acceptable, else what it must be; `unit` (e.g. " m")
    /// follows the limits in the message.
    pub fn violation(self, x: f64, unit: &str) -> Option<String> {
        let ok = match self {
            Bound::Any => true,
            Bound::Probability => (0.0..=1.0).contains(&x),
            Bound::Closed(lo, hi) => x >= lo && x <= hi,
            Bound::OpenClosed(lo, hi) => x > lo && x <= hi,
            Bound::Open(lo, hi) => x > lo && x < hi,
            Bound::PositiveMax(hi) => x > 0.0 && x <= hi,
            Bound::NonNegativeMax(hi) => (0.0..=hi).contains(&x),
        };
        if ok {
            return None;
        }
        let shown = shown_number(x);
        let (lo_ok, hi_txt) = match self {
            Bound::Any => return None,
            Bound::Probability => {
                return Some(format!("must be a probability in [0, 1], got {shown}"))
            }
            Bound::PositiveMax(hi) => (x > 0.0, hi),
            Bound::NonNegativeMax(hi) => (x >= 0.0, hi),
            Bound::Closed(lo, hi) | Bound::OpenClosed(lo, hi) | Bound::Open(lo, hi) => {
                // below a positive lower limit and not positive at all: say so plainly
                if lo > 0.0 && x <= 0.0 {
                    return Some(format!("must be positive, got {shown}"));
                }
                let (l, r) = match self {
                    Bound::Closed(..) => ('[', ']'),
                    Bound::OpenClosed(..) => ('(', ']'),
                    _ => ('(', ')'),
                };
                return Some(format!(
                    "must be in {l}{lo}, {hi}{r}, got {shown}{unit} (the bounds of every key: {BOUNDS_DOC})"
                ));
            }
        };
        Some(if !lo_ok {
            match self {
                Bound::PositiveMax(_) => format!("must be positive, got {shown}"),
                _ => format!("must be zero or positive, got {shown}"),
            }
        } else {
            format!(
                "must be at most {hi_txt}{unit}, got {shown} (the bounds of every key: {BOUNDS_DOC})"
            )
        })
    }
}

/// `a.b` from a prefix `a` (possibly empty) and a key `b`.
pub(crate) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// A TOML value's type with its article, for messages.
fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// The number of a TOML integer or float, `None` for other types.
pub(crate) fn number_of(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Integer(i) => Some(
            i64::from_str_radix(i.as_str(), i.radix())
                .map(|n| n as f64)
                .or_else(|_| u64::from_str_radix(i.as_str(), i.radix()).map(|n| n as f64))
                .unwrap_or(f64::NAN),
        ),
        DeValue::Float(f) => Some(f.as_str().parse::<f64>().unwrap_or(f64::NAN)),
        _ => None,
    }
}

/// Refuse any NaN or infinite float anywhere in the document (TOML allows
/// `nan` and `inf` literals), naming its dotted key.
pub(crate) fn refuse_non_finite(
    src: &Source<'_>,
    table: &DeTable<'_>,
    prefix: &str,
) -> Result<(), ScenarioError> {
    for (k, v) in table.iter() {
        let key = join(prefix, k.get_ref());
        refuse_non_finite_value(src, v, &key)?;
    }
    Ok(())
}

fn refuse_non_finite_value(
    src: &Source<'_>,
    v: &Spanned<DeValue<'_>>,
    key: &str,
) -> Result<(), ScenarioError> {
    match v.get_ref() {
        DeValue::Float(f) => {
            let x = f.as_str().parse::<f64>().unwrap_or(f64::NAN);
            if !x.is_finite() {
                return Err(src.error(
                    &v.span(),
                    key,
                    format!("must be a finite number, got {}", f.as_str()),
                ));
            }
        }
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                refuse_non_finite_value(src, item, &format!("{key}[{i}]"))?;
            }
        }
        DeValue::Table(t) => refuse_non_finite(src, t, key)?,
        _ => {}
    }
    Ok(())
}

/// A table being read: its keys are checked against the allowed ones on creation.
pub(crate) struct Table<'a, 'i> {
    pub src: &'a Source<'a>,
    pub table: &'a DeTable<'i>,
    /// Dotted path of this table, "" for the document root.
    pub path: String,
    /// Where the table is defined (its header), for missing keys.
    pub span: Range<usize>,
}

impl<'a, 'i> Table<'a, 'i> {
    /// Wraps `table`, refusing any key not in `allowed`.
    pub fn new(
        src: &'a Source<'a>,
        table: &'a DeTable<'i>,
        path: String,
        span: Range<usize>,
        allowed: &[&str],
    ) -> Result<Self, ScenarioError> {
        for k in table.keys() {
            let name: &str = k.get_ref();
            if !allowed.contains(&name) {
                let where_ = if path.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in table `{path}`")
                };
                return Err(src.error(
                    &k.span(),
                    &join(&path, name),
                    format!(
                        "unknown key `{name}` {where_}; expected one of: {}",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(Self {
            src,
            table,
            path,
            span,
        })
    }

    /// Dotted key of one of this table's keys.
    pub fn key(&self, key: &str) -> String {
        join(&self.path, key)
    }

    /// The entry of `key`: the key's span and the value.
    pub fn entry(&self, key: &str) -> Option<(Range<usize>, &'a Spanned<DeValue<'i>>)> {
        self.table.get_key_value(key).map(|(k, v)| (k.span(), v))
    }

    /// Whether `key` is present.
    pub fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// Span of `key` if present, else of the table's header.
    pub fn span_of(&self, key: &str) -> Range<usize> {
        self.entry(key)
            .map_or_else(|| self.span.clone(), |(s, _)| s)
    }

    /// An error at `key` (or at the table's header when the key is absent).
    pub fn error(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        self.src.error(&self.span_of(key), &self.key(key), message)
    }

    /// The error for a missing required key.
    pub fn missing(&self, key: &str) -> ScenarioError {
        let where_ = if self.path.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in table `{}`", self.path)
        };
        self.src.error(
            &self.span,
            &self.key(key),
            format!("missing required key `{key}` {where_}"),
        )
    }

    fn wrong_type(
        &self,
        key_span: &Range<usize>,
        key: &str,
        expected: &str,
        got: &DeValue<'_>,
    ) -> ScenarioError {
        self.src.error(
            key_span,
            key,
            format!("expected {expected}, got {}", type_name(got)),
        )
    }

    /// A sub-table, refusing unknown keys; `None` when absent.
    pub fn sub(&self, key: &str, allowed: &[&str]) -> Result<Option<Table<'a, 'i>>, ScenarioError> {
        let Some((ks, v)) = self.entry(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::Table(t) => {
                Table::new(self.src, t, self.key(key), v.span(), allowed).map(Some)
            }
            other => Err(self.wrong_type(&ks, &self.key(key), "a table", other)),
        }
    }

    /// An optional number within `bound`.
    pub fn opt_num(&self, key: &str, bound: Bound) -> Result<Option<f64>, ScenarioError> {
        let Some((ks, v)) = self.entry(key) else {
            return Ok(None);
        };
        num_value(self.src, &ks, &self.key(key), v.get_ref(), bound).map(Some)
    }

    /// A number within `bound`, `default` when absent.
    pub fn num(&self, key: &str, default: f64, bound: Bound) -> Result<f64, ScenarioError> {
        Ok(self.opt_num(key, bound)?.unwrap_or(default))
    }

    /// A required number within `bound`.
    pub fn req_num(&self, key: &str, bound: Bound) -> Result<f64, ScenarioError> {
        self.opt_num(key, bound)?.ok_or_else(|| self.missing(key))
    }

    /// A non-negative integer (u64), `default` when absent.
    pub fn u64(&self, key: &str, default: u64) -> Result<u64, ScenarioError> {
        let Some((ks, v)) = self.entry(key) else {
            return Ok(default);
        };
        match v.get_ref() {
            DeValue::Integer(i) => u64::from_str_radix(i.as_str(), i.radix()).map_err(|_| {
                self.src.error(
                    &ks,
                    &self.key(key),
                    format!("must be an integer in [0, {}], got {i}", u64::MAX),
                )
            }),
            other => Err(self.wrong_type(&ks, &self.key(key), "an integer", other)),
        }
    }

    /// An optional string.
    pub fn opt_str(&self, key: &str) -> Result<Option<&'a str>, ScenarioError> {
        let Some((ks, v)) = self.entry(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::String(s) => Ok(Some(s.as_ref())),
            other => Err(self.wrong_type(&ks, &self.key(key), "a string", other)),
        }
    }

    /// A boolean, `default` when absent.
    pub fn boolean(&self, key: &str, default: bool) -> Result<bool, ScenarioError> {
        let Some((ks, v)) = self.entry(key) else {
            return Ok(default);
        };
        match v.get_ref() {
            DeValue::Boolean(b) => Ok(*b),
            other => Err(self.wrong_type(&ks, &self.key(key), "a boolean (true or false)", other)),
        }
    }

    /// One of the named choices, `default` when absent.
    pub fn choice<T: Copy>(
        &self,
        key: &str,
        choices: &[(&str, T)],
        default: T,
    ) -> Result<T, ScenarioError> {
        let Some(s) = self.opt_str(key)? else {
            return Ok(default);
        };
        choices
            .iter()
            .find(|(name, _)| *name == s)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                let names: Vec<String> = choices.iter().map(|(n, _)| format!("\"{n}\"")).collect();
                self.error(
                    key,
                    format!("must be one of {}, got \"{s}\"", names.join(", ")),
                )
            })
    }

    /// An optional array.
    pub fn opt_array(
        &self,
        key: &str,
    ) -> Result<Option<(Range<usize>, &'a DeArray<'i>)>, ScenarioError> {
        let Some((ks, v)) = self.entry(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::Array(a) => Ok(Some((ks, a))),
            other => Err(self.wrong_type(&ks, &self.key(key), "an array", other)),
        }
    }

    /// An optional array of exactly `N` numbers, each within `bound`.
    pub fn opt_numbers<const N: usize>(
        &self,
        key: &str,
        bound: Bound,
    ) -> Result<Option<[f64; N]>, ScenarioError> {
        let Some((ks, a)) = self.opt_array(key)? else {
            return Ok(None);
        };
        numbers_of::<N>(self.src, &ks, &self.key(key), a, bound).map(Some)
    }

    /// An optional 3-vector, each coordinate within `bound`.
    pub fn opt_vec3(&self, key: &str, bound: Bound) -> Result<Option<DVec3>, ScenarioError> {
        Ok(self.opt_numbers::<3>(key, bound)?.map(DVec3::from_array))
    }

    /// A 3-vector, each coordinate within `bound`, `default` when absent.
    pub fn vec3(&self, key: &str, default: DVec3, bound: Bound) -> Result<DVec3, ScenarioError> {
        Ok(self.opt_vec3(key, bound)?.unwrap_or(default))
    }

    /// A required 3-vector, each coordinate within `bound`.
    pub fn req_vec3(&self, key: &str, bound: Bound) -> Result<DVec3, ScenarioError> {
        self.opt_vec3(key, bound)?.ok_or_else(|| self.missing(key))
    }
}

/// The number of `v` (an integer or a float) within `bound`.
pub(crate) fn num_value(
    src: &Source<'_>,
    span: &Range<usize>,
    key: &str,
    v: &DeValue<'_>,
    bound: Bound,
) -> Result<f64, ScenarioError> {
    let x = number_of(v).ok_or_else(|| {
        src.error(
            span,
            key,
            format!("expected a number, got {}", type_name(v)),
        )
    })?;
    if !x.is_finite() {
        return Err(src.error(span, key, format!("must be a finite number, got {x}")));
    }
    match bound.violation(x, unit_of(key)) {
        Some(msg) => Err(src.error(span, key, msg)),
        None => Ok(x),
    }
}

/// Exactly `N` numbers, each within `bound`, from an array whose key is `key`.
pub(crate) fn numbers_of<const N: usize>(
    src: &Source<'_>,
    span: &Range<usize>,
    key: &str,
    a: &DeArray<'_>,
    bound: Bound,
) -> Result<[f64; N], ScenarioError> {
    if a.len() != N {
        return Err(src.error(
            span,
            key,
            format!("expected an array of {N} numbers, got {} items", a.len()),
        ));
    }
    let mut out = [0.0; N];
    for (i, (o, item)) in out.iter_mut().zip(a.iter()).enumerate() {
        *o = num_value(
            src,
            &item.span(),
            &format!("{key}[{i}]"),
            item.get_ref(),
            bound,
        )?;
    }
    Ok(out)
}

/// Points of `N` coordinates from an array of arrays (a path), at least
/// `min` and at most `max` of them, each coordinate within `bound`.
pub(crate) fn points_of<const N: usize>(
    src: &Source<'_>,
    span: &Range<usize>,
    key: &str,
    a: &DeArray<'_>,
    (min, max): (usize, usize),
    bound: Bound,
) -> Result<Vec<[f64; N]>, ScenarioError> {
    if a.len() < min {
        return Err(src.error(
            span,
            key,
            format!("needs at least {min} points, got {}", a.len()),
        ));
    }
    if a.len() > max {
        return Err(src.error(
            span,
            key,
            format!(
                "has {} points; at most {max} are allowed (the bounds of every key: {BOUNDS_DOC})",
                a.len()
            ),
        ));
    }
    a.iter()
        .enumerate()
        .map(|(i, item)| {
            let k = format!("{key}[{i}]");
            match item.get_ref() {
                DeValue::Array(p) => numbers_of::<N>(src, &item.span(), &k, p, bound),
                other => Err(src.error(
                    &item.span(),
                    &k,
                    format!("expected an array of {N} numbers, got {}", type_name(other)),
                )),
            }
        })
        .collect()
}

/// Converts a parsed value into a plain `toml::Value` (for `[planner.NAME]` tables).
pub(crate) fn to_value(
    src: &Source<'_>,
    v: &Spanned<DeValue<'_>>,
    key: &str,
) -> Result<toml::Value, ScenarioError> {
    Ok(match v.get_ref() {
        DeValue::String(s) => toml::Value::String(s.to_string()),
        DeValue::Integer(i) => {
            toml::Value::Integer(i64::from_str_radix(i.as_str(), i.radix()).map_err(|_| {
                src.error(
                    &v.span(),
                    key,
                    format!("integer {i} does not fit in 64 bits"),
                )
            })?)
        }
        DeValue::Float(_) => {
            toml::Value::Float(num_value(src, &v.span(), key, v.get_ref(), Bound::Any)?)
        }
        DeValue::Boolean(b) => toml::Value::Boolean(*b),
        DeValue::Datetime(d) => toml::Value::Datetime(*d),
        DeValue::Array(a) => toml::Value::Array(
            a.iter()
                .enumerate()
                .map(|(i, item)| to_value(src, item, &format!("{key}[{i}]")))
                .collect::<Result<_, _>>()?,
        ),
        DeValue::Table(t) => toml::Value::Table(to_table(src, t, key)?),
    })
}

/// Converts a parsed table into a plain `toml::Table`.
pub(crate) fn to_table(
    src: &Source<'_>,
    t: &DeTable<'_>,
    key: &str,
) -> Result<toml::Table, ScenarioError> {
    t.iter()
        .map(|(k, v)| {
            Ok((
                k.get_ref().to_string(),
                to_value(src, v, &join(key, k.get_ref()))?,
            ))
        })
        .collect()
}
