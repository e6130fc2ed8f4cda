//! The Pinball configuration file: parser, validation, and the built-in tables.
//!
//! The format (Konidaris's, also read by RLPy) has one item per line; blank lines and trailing
//! spaces are ignored:
//!
//! ```text
//! ball r                      ball radius
//! target x y R                goal centre and radius
//! start x1 y1 [x2 y2 …]       one or more start points
//! polygon x1 y1 … xn yn       an obstacle, implicitly closed, n ≥ 3
//! ```
//!
//! Coordinates lie in the unit square and radii are positive. Exactly one `ball`, `target` and
//! `start` line is required; `polygon` lines may repeat.

use std::fmt;
use std::path::Path;

use skillbus_wire::msg::{Geometry, Polygon};

/// The built-in configurations, by name, with their text (the files of `data/pinball/`).
const BUILTINS: &[(&str, &str)] = &[
    (
        "simple",
        include_str!("../../data/pinball/pinball_simple_single.cfg"),
    ),
    (
        "hard",
        include_str!("../../data/pinball/pinball_hard_single.cfg"),
    ),
    // The seed's second instance (§3.3): the hard table with a second start point.
    (
        "hard-two",
        include_str!("../../data/pinball/pinball_hard_two_start.cfg"),
    ),
    (
        "medium",
        include_str!("../../data/pinball/pinball_medium.cfg"),
    ),
    ("box", include_str!("../../data/pinball/pinball_box.cfg")),
    (
        "empty",
        include_str!("../../data/pinball/pinball_empty.cfg"),
    ),
];

/// A validated Pinball table: ball radius, goal, start points and obstacles.
#[derive(Debug, Clone, PartialEq)]
pub struct PinballConfig {
    ball_radius: f64,
    target: [f64; 2],
    target_radius: f64,
    starts: Vec<[f64; 2]>,
    polygons: Vec<Vec<[f64; 2]>>,
}

/// Where a configuration error is: file name, and 1-based line and column when it is on a line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ConfigError {
    /// The file name (or `<builtin NAME>`, or what the caller passed to [`PinballConfig::parse`]).
    pub file: String,
    /// 1-based line and column of the offending token; `None` for whole-file problems.
    pub at: Option<(usize, usize)>,
    /// What was wrong.
    pub kind: ConfigErrorKind,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some((line, column)) => write!(f, "{}:{line}:{column}: {}", self.file, self.kind),
            None => write!(f, "{}: {}", self.file, self.kind),
        }
    }
}

/// What was wrong with a configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigErrorKind {
    /// A line starts with something other than `ball`, `target`, `start` or `polygon`.
    #[error("unknown tag `{0}`: expected `ball`, `target`, `start` or `polygon`")]
    UnknownTag(String),
    /// A token that does not parse as a number.
    #[error("expected a number, found `{0}`")]
    NotANumber(String),
    /// `inf`, `NaN` and the like.
    #[error("expected a finite number, found `{0}`")]
    NotFinite(String),
    /// `ball` or `target` with the wrong number of values.
    #[error("`{tag}` takes {expected}, found {found} number(s)")]
    WrongCount {
        tag: &'static str,
        expected: &'static str,
        found: usize,
    },
    /// `start` or `polygon` with an odd (or zero) count of coordinates.
    #[error("`{tag}` takes x y pairs, found an odd count ({found} numbers)")]
    OddCount { tag: &'static str, found: usize },
    /// A polygon with fewer than 3 vertices.
    #[error("`polygon` needs at least 3 vertices, found {0}")]
    TooFewVertices(usize),
    /// A coordinate outside `[0, 1]`.
    #[error("coordinate {0} is outside the unit square [0, 1]")]
    OutsideUnitSquare(f64),
    /// A zero or negative ball or target radius.
    #[error("`{tag}` radius must be positive, found {value}")]
    NonPositiveRadius { tag: &'static str, value: f64 },
    /// A second `ball`, `target` or `start` line.
    #[error("duplicate `{tag}` (first given on line {first_line})")]
    Duplicate {
        tag: &'static str,
        first_line: usize,
    },
    /// No `ball`, `target` or `start` line.
    #[error("missing `{0}` line")]
    Missing(&'static str),
    /// The file could not be read.
    #[error("cannot read the file: {0}")]
    Io(String),
    /// [`PinballConfig::resolve`]: neither an existing file nor a built-in name.
    #[error("no such file, and not a built-in configuration (built-ins: {})", builtin_names().join(", "))]
    NotFound,
}

/// Names of the built-in configurations, in a fixed order.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|(name, _)| *name).collect()
}

/// One whitespace-separated token and its 1-based column.
struct Token<'a> {
    text: &'a str,
    column: usize,
}

fn tokens(line: &str) -> Vec<Token<'_>> {
    let mut out = Vec::new();
    let mut start: Option<(usize, usize)> = None; // (byte offset, column)
    let mut column = 0;
    for (offset, ch) in line.char_indices() {
        column += 1;
        if ch.is_whitespace() {
            if let Some((s, c)) = start.take() {
                out.push(Token {
                    text: &line[s..offset],
                    column: c,
                });
            }
        } else if start.is_none() {
            start = Some((offset, column));
        }
    }
    if let Some((s, c)) = start {
        out.push(Token {
            text: &line[s..],
            column: c,
        });
    }
    out
}

/// Parser state: the file name for errors and the items seen so far.
struct Parser<'a> {
    file: &'a str,
    ball: Option<(usize, f64)>,
    target: Option<(usize, [f64; 3])>,
    start: Option<(usize, Vec<[f64; 2]>)>,
    polygons: Vec<Vec<[f64; 2]>>,
}

impl Parser<'_> {
    fn err(&self, line: usize, column: usize, kind: ConfigErrorKind) -> ConfigError {
        ConfigError {
            file: self.file.to_owned(),
            at: Some((line, column)),
            kind,
        }
    }

    fn numbers(&self, line: usize, toks: &[Token<'_>]) -> Result<Vec<f64>, ConfigError> {
        toks.iter()
            .map(|t| match t.text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(self.err(
                    line,
                    t.column,
                    ConfigErrorKind::NotFinite(t.text.to_owned()),
                )),
                Err(_) => Err(self.err(
                    line,
                    t.column,
                    ConfigErrorKind::NotANumber(t.text.to_owned()),
                )),
            })
            .collect()
    }

    /// Checks that every number is a coordinate in [0, 1].
    fn unit_square(
        &self,
        line: usize,
        toks: &[Token<'_>],
        values: &[f64],
    ) -> Result<(), ConfigError> {
        for (t, &v) in toks.iter().zip(values) {
            if !(0.0..=1.0).contains(&v) {
                return Err(self.err(line, t.column, ConfigErrorKind::OutsideUnitSquare(v)));
            }
        }
        Ok(())
    }

    fn pairs(
        &self,
        tag: &'static str,
        line: usize,
        tag_col: usize,
        toks: &[Token<'_>],
    ) -> Result<Vec<[f64; 2]>, ConfigError> {
        let values = self.numbers(line, toks)?;
        if values.len() % 2 != 0 || values.is_empty() {
            let column = toks.last().map_or(tag_col, |t| t.column);
            return Err(self.err(
                line,
                column,
                ConfigErrorKind::OddCount {
                    tag,
                    found: values.len(),
                },
            ));
        }
        self.unit_square(line, toks, &values)?;
        Ok(values.chunks_exact(2).map(|p| [p[0], p[1]]).collect())
    }

    fn line(&mut self, number: usize, text: &str) -> Result<(), ConfigError> {
        let toks = tokens(text);
        let Some((tag, args)) = toks.split_first() else {
            return Ok(());
        };
        match tag.text {
            "ball" => {
                if let Some((first_line, _)) = self.ball {
                    return Err(self.err(
                        number,
                        tag.column,
                        ConfigErrorKind::Duplicate {
                            tag: "ball",
                            first_line,
                        },
                    ));
                }
                let v = self.numbers(number, args)?;
                if v.len() != 1 {
                    let column = args.get(1).map_or(tag.column, |t| t.column);
                    let kind = ConfigErrorKind::WrongCount {
                        tag: "ball",
                        expected: "1 number (the radius)",
                        found: v.len(),
                    };
                    return Err(self.err(number, column, kind));
                }
                if v[0] <= 0.0 {
                    let kind = ConfigErrorKind::NonPositiveRadius {
                        tag: "ball",
                        value: v[0],
                    };
                    return Err(self.err(number, args[0].column, kind));
                }
                self.ball = Some((number, v[0]));
            }
            "target" => {
                if let Some((first_line, _)) = self.target {
                    return Err(self.err(
                        number,
                        tag.column,
                        ConfigErrorKind::Duplicate {
                            tag: "target",
                            first_line,
                        },
                    ));
                }
                let v = self.numbers(number, args)?;
                if v.len() != 3 {
                    let column = args.get(3).map_or(tag.column, |t| t.column);
                    let kind = ConfigErrorKind::WrongCount {
                        tag: "target",
                        expected: "3 numbers (x y radius)",
                        found: v.len(),
                    };
                    return Err(self.err(number, column, kind));
                }
                self.unit_square(number, &args[..2], &v[..2])?;
                if v[2] <= 0.0 {
                    let kind = ConfigErrorKind::NonPositiveRadius {
                        tag: "target",
                        value: v[2],
                    };
                    return Err(self.err(number, args[2].column, kind));
                }
                self.target = Some((number, [v[0], v[1], v[2]]));
            }
            "start" => {
                if let Some((first_line, _)) = self.start {
                    return Err(self.err(
                        number,
                        tag.column,
                        ConfigErrorKind::Duplicate {
                            tag: "start",
                            first_line,
                        },
                    ));
                }
                let points = self.pairs("start", number, tag.column, args)?;
                self.start = Some((number, points));
            }
            "polygon" => {
                let points = self.pairs("polygon", number, tag.column, args)?;
                if points.len() < 3 {
                    let column = args.last().map_or(tag.column, |t| t.column);
                    return Err(self.err(
                        number,
                        column,
                        ConfigErrorKind::TooFewVertices(points.len()),
                    ));
                }
                self.polygons.push(points);
            }
            other => {
                return Err(self.err(
                    number,
                    tag.column,
                    ConfigErrorKind::UnknownTag(other.to_owned()),
                ));
            }
        }
        Ok(())
    }

    fn finish(self) -> Result<PinballConfig, ConfigError> {
        let missing = |what| ConfigError {
            file: self.file.to_owned(),
            at: None,
            kind: ConfigErrorKind::Missing(what),
        };
        let (_, ball_radius) = self.ball.ok_or_else(|| missing("ball"))?;
        let (_, [tx, ty, target_radius]) = self.target.ok_or_else(|| missing("target"))?;
        let (_, starts) = self.start.ok_or_else(|| missing("start"))?;
        Ok(PinballConfig {
            ball_radius,
            target: [tx, ty],
            target_radius,
            starts,
            polygons: self.polygons,
        })
    }
}

impl PinballConfig {
    /// Parses configuration text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ConfigError> {
        let mut parser = Parser {
            file,
            ball: None,
            target: None,
            start: None,
            polygons: Vec::new(),
        };
        for (index, line) in text.lines().enumerate() {
            parser.line(index + 1, line)?;
        }
        parser.finish()
    }

    /// Reads and parses a configuration file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            file: file.clone(),
            at: None,
            kind: ConfigErrorKind::Io(e.to_string()),
        })?;
        Self::parse(&text, &file)
    }

    /// A built-in configuration by name (see [`builtin_names`]).
    pub fn builtin(name: &str) -> Result<Self, ConfigError> {
        match BUILTINS.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => Self::parse(text, &format!("<builtin {n}>")),
            None => Err(ConfigError {
                file: name.to_owned(),
                at: None,
                kind: ConfigErrorKind::NotFound,
            }),
        }
    }

    /// An existing file path, else a built-in name; the error lists the built-ins.
    pub fn resolve(arg: &str) -> Result<Self, ConfigError> {
        if Path::new(arg).is_file() {
            Self::load(arg)
        } else {
            Self::builtin(arg)
        }
    }

    /// Ball radius.
    pub fn ball_radius(&self) -> f64 {
        self.ball_radius
    }

    /// Goal centre.
    pub fn target(&self) -> [f64; 2] {
        self.target
    }

    /// Goal radius (the ball's centre must come closer than this).
    pub fn target_radius(&self) -> f64 {
        self.target_radius
    }

    /// Start points, at least one.
    pub fn starts(&self) -> &[[f64; 2]] {
        &self.starts
    }

    /// Obstacles, each with at least 3 vertices, implicitly closed.
    pub fn polygons(&self) -> &[Vec<[f64; 2]>] {
        &self.polygons
    }

    /// The table for drawing: obstacles, the ball at the first start, and the target.
    pub fn geometry(&self) -> Geometry {
        let start = self.starts.first().copied().unwrap_or([0.0, 0.0]);
        Geometry {
            polygons: self
                .polygons
                .iter()
                .map(|p| Polygon { points: p.clone() })
                .collect(),
            circles: vec![
                ("ball".to_owned(), start, self.ball_radius),
                ("target".to_owned(), self.target, self.target_radius),
            ],
            ..Geometry::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const MINI: &str = "ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9\n";

    fn err(text: &str) -> ConfigError {
        match PinballConfig::parse(text, "t.cfg") {
            Err(e) => e,
            Ok(c) => panic!("parsed {c:?}"),
        }
    }

    #[test]
    fn builtins_parse() {
        for name in builtin_names() {
            let c = PinballConfig::builtin(name).unwrap();
            assert!(!c.starts().is_empty(), "{name}");
        }
        let simple = PinballConfig::builtin("simple").unwrap();
        assert_eq!(simple.ball_radius(), 0.02);
        assert_eq!(simple.target(), [0.9, 0.2]);
        assert_eq!(simple.target_radius(), 0.04);
        assert_eq!(simple.starts(), &[[0.2, 0.9]]);
        assert_eq!(simple.polygons().len(), 10);
        assert_eq!(simple.polygons()[5].len(), 8);
        assert_eq!(PinballConfig::builtin("hard").unwrap().polygons().len(), 18);
        let two = PinballConfig::builtin("hard-two").unwrap();
        assert_eq!(two.starts(), &[[0.055, 0.95], [0.945, 0.95]]);
        assert_eq!(
            two.polygons(),
            PinballConfig::builtin("hard").unwrap().polygons()
        );
        // The box file has no trailing newline; the hard one has trailing spaces.
        assert_eq!(PinballConfig::builtin("box").unwrap().polygons().len(), 5);
    }

    #[test]
    fn resolve_path_then_builtin() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/pinball/pinball_medium.cfg"
        );
        assert_eq!(
            PinballConfig::resolve(path).unwrap(),
            PinballConfig::builtin("medium").unwrap()
        );
        let e = PinballConfig::resolve("no-such-table").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("simple, hard, hard-two, medium, box, empty"),
            "{msg}"
        );
        assert!(msg.starts_with("no-such-table: "), "{msg}");
    }

    #[test]
    fn load_reports_io_errors() {
        let e = PinballConfig::load("/nonexistent/x.cfg").unwrap_err();
        assert!(matches!(e.kind, ConfigErrorKind::Io(_)));
        assert!(e.to_string().starts_with("/nonexistent/x.cfg: cannot read"));
    }

    #[test]
    fn errors_name_line_and_column() {
        let e = err(&format!("{MINI}\npolygon 0.1 0.1 0.2 x 0.3 0.3\n"));
        assert_eq!(e.at, Some((5, 21)));
        assert_eq!(e.kind, ConfigErrorKind::NotANumber("x".into()));
        assert_eq!(e.to_string(), "t.cfg:5:21: expected a number, found `x`");

        let e = err(&format!("{MINI}  wall 0 0\n"));
        assert_eq!(
            (e.at, e.kind),
            (Some((4, 3)), ConfigErrorKind::UnknownTag("wall".into()))
        );

        let e = err(&format!("{MINI}polygon 0.1 0.1 0.2 0.2\n"));
        assert_eq!(e.kind, ConfigErrorKind::TooFewVertices(2));

        let e = err(&format!("{MINI}polygon 0.1 0.1 0.2 0.2 0.3\n"));
        assert_eq!(
            e.kind,
            ConfigErrorKind::OddCount {
                tag: "polygon",
                found: 5
            }
        );
        assert_eq!(e.at, Some((4, 25)));

        let e = err("ball 0.02 0.03\ntarget 0.9 0.2 0.04\nstart 0.2 0.9\n");
        assert!(matches!(
            e.kind,
            ConfigErrorKind::WrongCount {
                tag: "ball",
                found: 2,
                ..
            }
        ));
        assert_eq!(e.at, Some((1, 11)));

        let e = err("ball 0.02\ntarget 0.9 0.2\nstart 0.2 0.9\n");
        assert!(matches!(
            e.kind,
            ConfigErrorKind::WrongCount {
                tag: "target",
                found: 2,
                ..
            }
        ));

        let e = err("ball 0.02\ntarget 0.9 0.2 0.04\nstart 0.2 0.9 0.3\n");
        assert_eq!(
            e.kind,
            ConfigErrorKind::OddCount {
                tag: "start",
                found: 3
            }
        );

        let e = err("ball 0.02\ntarget 0.9 0.2 0.04\nstart\n");
        assert_eq!(
            e.kind,
            ConfigErrorKind::OddCount {
                tag: "start",
                found: 0
            }
        );

        let e = err(&format!("{MINI}polygon 0.1 0.1 1.5 0.2 0.3 0.3\n"));
        assert_eq!(
            (e.at, e.kind),
            (Some((4, 17)), ConfigErrorKind::OutsideUnitSquare(1.5))
        );

        let e = err("ball 0\ntarget 0.9 0.2 0.04\nstart 0.2 0.9\n");
        assert_eq!(
            e.kind,
            ConfigErrorKind::NonPositiveRadius {
                tag: "ball",
                value: 0.0
            }
        );

        let e = err("ball 0.02\ntarget 0.9 0.2 -1\nstart 0.2 0.9\n");
        assert_eq!(
            e.kind,
            ConfigErrorKind::NonPositiveRadius {
                tag: "target",
                value: -1.0
            }
        );

        let e = err("ball 0.02\ntarget 1.2 0.2 0.04\nstart 0.2 0.9\n");
        assert_eq!(e.kind, ConfigErrorKind::OutsideUnitSquare(1.2));

        let e = err("ball inf\n");
        assert_eq!(e.kind, ConfigErrorKind::NotFinite("inf".into()));

        let e = err("ball 0.02\nball 0.03\n");
        assert_eq!(
            (e.at, e.kind),
            (
                Some((2, 1)),
                ConfigErrorKind::Duplicate {
                    tag: "ball",
                    first_line: 1
                }
            )
        );

        let e = err("ball 0.02\ntarget 0.9 0.2 0.04\ntarget 0.9 0.2 0.04\n");
        assert_eq!(
            e.kind,
            ConfigErrorKind::Duplicate {
                tag: "target",
                first_line: 2
            }
        );
    }

    #[test]
    fn missing_items_are_named() {
        assert_eq!(err("").kind, ConfigErrorKind::Missing("ball"));
        assert_eq!(err("ball 0.02\n").kind, ConfigErrorKind::Missing("target"));
        let e = err("ball 0.02\ntarget 0.9 0.2 0.04\n\n");
        assert_eq!(
            (e.at, e.kind.clone()),
            (None, ConfigErrorKind::Missing("start"))
        );
        assert_eq!(e.to_string(), "t.cfg: missing `start` line");
    }

    #[test]
    fn multiple_starts_and_whitespace() {
        let c = PinballConfig::parse(
            "\n  ball\t0.02  \r\ntarget 0.9 0.2 0.04\nstart 0.2 0.9 0.5 0.5 0.1 0.1 \n",
            "t",
        )
        .unwrap();
        assert_eq!(c.starts(), &[[0.2, 0.9], [0.5, 0.5], [0.1, 0.1]]);
        assert!(c.polygons().is_empty());
    }

    #[test]
    fn geometry_exports_table() {
        let c = PinballConfig::builtin("simple").unwrap();
        let g = c.geometry();
        assert_eq!(g.polygons.len(), 10);
        assert_eq!(g.polygons[4].points[0], [0.35, 0.4]);
        assert_eq!(g.circles[0], ("ball".to_owned(), [0.2, 0.9], 0.02));
        assert_eq!(g.circles[1], ("target".to_owned(), [0.9, 0.2], 0.04));
    }

    proptest! {
        #[test]
        fn garbage_never_panics(text in "\\PC*") {
            let _ = PinballConfig::parse(&text, "fuzz");
        }

        #[test]
        fn plausible_garbage_never_panics(lines in prop::collection::vec(
            (prop::sample::select(vec!["ball", "target", "start", "polygon", "bal", ""]),
             prop::collection::vec(prop::sample::select(vec!["0.5", "-1", "1e400", "nan", "x", "0", "1", "0.25", "2"]), 0..9)),
            0..8)) {
            let text: String = lines.iter().map(|(t, n)| format!("{t} {}\n", n.join(" "))).collect();
            if let Ok(c) = PinballConfig::parse(&text, "fuzz") {
                prop_assert!(c.ball_radius() > 0.0 && c.target_radius() > 0.0 && !c.starts().is_empty());
                prop_assert!(c.polygons().iter().all(|p| p.len() >= 3));
            }
        }

        #[test]
        fn bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
            let text = String::from_utf8_lossy(&bytes);
            let _ = PinballConfig::parse(&text, "fuzz");
        }
    }
}
