//! Query parameters of `library/**` (Zenoh selector syntax, `key?a=1;b=2`): parsing them on the
//! store's side, writing them on the client's, with clear errors for typos and bad values.
//!
//! Filter values cannot contain `;` (the selector separator). Cursors are opaque (hex).

use std::fmt::Write as _;

/// Page size when a query gives no `limit`.
pub const DEFAULT_LIMIT: usize = 100;
/// Largest `limit` a store accepts.
pub const MAX_LIMIT: usize = 1000;
/// Largest number of skills one tree or forest reply carries.
pub const MAX_TREE: usize = 10_000;

/// Parsed `name=value` pairs of a selector.
#[derive(Debug, Clone, PartialEq)]
pub struct Params<'a> {
    pairs: Vec<(&'a str, &'a str)>,
}

impl<'a> Params<'a> {
    /// Splits `text` (`a=1;b=2`), refusing names not in `allowed` (names starting with `_` are
    /// Zenoh's own and ignored) and repeated names.
    pub fn parse(text: &'a str, allowed: &[&str]) -> Result<Params<'a>, String> {
        let mut pairs: Vec<(&str, &str)> = Vec::new();
        for kv in text.split(';').filter(|kv| !kv.is_empty()) {
            let (k, v) = kv.split_once('=').unwrap_or((kv, ""));
            if k.starts_with('_') {
                continue;
            }
            if !allowed.contains(&k) {
                return Err(format!(
                    "unknown parameter {k:?} (this query takes: {})",
                    allowed.join(", ")
                ));
            }
            if pairs.iter().any(|(seen, _)| *seen == k) {
                return Err(format!("parameter {k:?} given twice"));
            }
            pairs.push((k, v));
        }
        Ok(Params { pairs })
    }

    /// The value of `name`, if given (possibly empty).
    pub fn get(&self, name: &str) -> Option<&'a str> {
        self.pairs.iter().find(|(k, _)| *k == name).map(|(_, v)| *v)
    }

    /// A non-empty string value.
    pub fn text(&self, name: &str) -> Result<Option<String>, String> {
        match self.get(name) {
            None => Ok(None),
            Some("") => Err(format!("parameter {name} is empty")),
            Some(v) => Ok(Some(v.to_owned())),
        }
    }

    /// An unsigned integer value.
    pub fn number(&self, name: &str) -> Result<Option<u64>, String> {
        self.get(name)
            .map(|v| {
                v.parse::<u64>()
                    .map_err(|_| format!("parameter {name}={v:?} is not a non-negative integer"))
            })
            .transpose()
    }

    /// `true`/`false` (a bare `name` means true).
    pub fn flag(&self, name: &str) -> Result<bool, String> {
        match self.get(name) {
            None | Some("false") => Ok(false),
            Some("" | "true") => Ok(true),
            Some(v) => Err(format!("parameter {name}={v:?} is not true or false")),
        }
    }

    /// `limit`, defaulting to `default` and capped at `max`.
    pub fn limit(&self, default: usize, max: usize) -> Result<usize, String> {
        match self.number("limit")? {
            None => Ok(default),
            Some(0) => Err("parameter limit must be at least 1".to_owned()),
            Some(n) => Ok((n as usize).min(max)),
        }
    }
}

/// Which skills a listing (or an applicability query) considers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Filter {
    pub env: Option<String>,
    pub abstraction: Option<String>,
    pub tag: Option<String>,
    pub parent: Option<String>,
    /// Include retired skills.
    pub retired: bool,
    /// Every version of each listed skill, oldest first, instead of its latest (one query per
    /// page of skills, for exports).
    pub versions: bool,
}

/// Where a page starts and how long it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    pub limit: usize,
    pub offset: usize,
    /// Start after this skill id (from a previous page's cursor).
    pub after: Option<String>,
}

impl Default for Page {
    fn default() -> Self {
        Page {
            limit: DEFAULT_LIMIT,
            offset: 0,
            after: None,
        }
    }
}

/// Parameters of `library/skills`.
pub const LIST_PARAMS: &[&str] = &[
    "env",
    "abstraction",
    "tag",
    "parent",
    "retired",
    "versions",
    "limit",
    "offset",
    "after",
];
/// Parameters of `library/applicable/{env}`.
pub const APPLICABLE_PARAMS: &[&str] = &["state", "abstraction", "tag", "limit"];

/// Parses a listing query.
pub fn list_query(text: &str) -> Result<(Filter, Page), String> {
    let p = Params::parse(text, LIST_PARAMS)?;
    let filter = Filter {
        env: p.text("env")?,
        abstraction: p.text("abstraction")?,
        tag: p.text("tag")?,
        parent: p.text("parent")?,
        retired: p.flag("retired")?,
        versions: p.flag("versions")?,
    };
    let page = Page {
        limit: p.limit(DEFAULT_LIMIT, MAX_LIMIT)?,
        offset: p.number("offset")?.unwrap_or(0) as usize,
        after: p.text("after")?.map(|c| decode_cursor(&c)).transpose()?,
    };
    Ok((filter, page))
}

/// An applicability query: the state, the filter (env set by the caller), the page size.
#[derive(Debug, Clone, PartialEq)]
pub struct ApplicableQuery {
    pub state: Vec<f64>,
    pub abstraction: Option<String>,
    pub tag: Option<String>,
    pub limit: usize,
}

/// Parses an applicability query.
pub fn applicable_query(text: &str) -> Result<ApplicableQuery, String> {
    let p = Params::parse(text, APPLICABLE_PARAMS)?;
    let state = p
        .get("state")
        .ok_or("missing parameter state (e.g. state=0.2,0.9,0,0)")?;
    Ok(ApplicableQuery {
        state: parse_state(state)?,
        abstraction: p.text("abstraction")?,
        tag: p.text("tag")?,
        limit: p.limit(DEFAULT_LIMIT, MAX_LIMIT)?,
    })
}

/// Parses `x,y,…` into finite numbers.
pub fn parse_state(text: &str) -> Result<Vec<f64>, String> {
    if text.trim().is_empty() {
        return Err("state is empty".to_owned());
    }
    text.split(',')
        .enumerate()
        .map(|(i, v)| match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(format!("state value {i} ({v:?}) is not finite")),
            Err(_) => Err(format!("state value {i} ({v:?}) is not a number")),
        })
        .collect()
}

/// Writes a state so that [`parse_state`] reads back the same numbers exactly.
pub fn format_state(state: &[f64]) -> String {
    let mut s = String::new();
    for (i, x) in state.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "{x:?}");
    }
    s
}

/// The opaque cursor that continues a listing after skill `id`.
pub fn encode_cursor(id: &str) -> String {
    id.bytes().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// Reads a cursor written by [`encode_cursor`].
pub fn decode_cursor(cursor: &str) -> Result<String, String> {
    let bad = || format!("bad cursor {cursor:?} (use the `next` of a previous page)");
    if !cursor.len().is_multiple_of(2) {
        return Err(bad());
    }
    let bytes = (0..cursor.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(cursor.get(i..i + 2).unwrap_or("zz"), 16))
        .collect::<Result<Vec<u8>, _>>()
        .map_err(|_| bad())?;
    String::from_utf8(bytes).map_err(|_| bad())
}

/// Builds `key?a=1;b=2` from the given pairs (in order).
pub fn selector(key: &str, pairs: &[(&str, String)]) -> String {
    if pairs.is_empty() {
        return key.to_owned();
    }
    let params: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
    format!("{key}?{}", params.join(";"))
}

impl Filter {
    /// The listing parameters this filter stands for.
    pub fn to_params(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        for (k, v) in [
            ("env", &self.env),
            ("abstraction", &self.abstraction),
            ("tag", &self.tag),
            ("parent", &self.parent),
        ] {
            if let Some(v) = v {
                out.push((k, v.clone()));
            }
        }
        if self.retired {
            out.push(("retired", "true".to_owned()));
        }
        if self.versions {
            out.push(("versions", "true".to_owned()));
        }
        out
    }
}

impl Page {
    /// The paging parameters this page stands for.
    pub fn to_params(&self) -> Vec<(&'static str, String)> {
        let mut out = vec![("limit", self.limit.to_string())];
        if self.offset > 0 {
            out.push(("offset", self.offset.to_string()));
        }
        if let Some(a) = &self.after {
            out.push(("after", encode_cursor(a)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn listing_parameters_round_trip() {
        let filter = Filter {
            env: Some("pinball".into()),
            tag: Some("chain".into()),
            retired: true,
            ..Filter::default()
        };
        let page = Page {
            limit: 7,
            offset: 3,
            after: Some("reach=1,x".into()),
        };
        let mut pairs = filter.to_params();
        pairs.extend(page.to_params());
        let sel = selector("k", &pairs);
        let (_, params) = sel.split_once('?').unwrap();
        assert_eq!(list_query(params).unwrap(), (filter, page));
    }

    #[test]
    fn typos_and_bad_values_are_named() {
        let err = list_query("evn=pinball").unwrap_err();
        assert!(err.contains("\"evn\"") && err.contains("env"), "{err}");
        assert!(list_query("limit=x").unwrap_err().contains("limit"));
        assert!(list_query("limit=0").is_err());
        assert!(list_query("env=").unwrap_err().contains("empty"));
        assert!(list_query("after=zz").unwrap_err().contains("cursor"));
        assert!(list_query("env=a;env=b").unwrap_err().contains("twice"));
        assert_eq!(list_query("limit=99999").unwrap().1.limit, MAX_LIMIT);
        assert!(list_query("_time=[..]").is_ok());
        let err = applicable_query("state=0.1,abc").unwrap_err();
        assert!(err.contains("value 1"), "{err}");
        assert!(applicable_query("state=0.1,inf").is_err());
        assert!(applicable_query("limit=3").unwrap_err().contains("state"));
    }

    proptest::proptest! {
        #[test]
        fn states_and_cursors_round_trip(
            state in proptest::collection::vec(-1e300f64..1e300, 1..8),
            id in "[^/*$?#;\\s]{1,20}",
        ) {
            proptest::prop_assert_eq!(parse_state(&format_state(&state)).unwrap(), state);
            proptest::prop_assert_eq!(decode_cursor(&encode_cursor(&id)).unwrap(), id);
        }
    }
}
