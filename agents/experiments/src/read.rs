//! Reading the harness CSVs back (for figures and reports); columns are found by header name.

use std::fs::File;
use std::path::Path;
use std::str::FromStr;

use crate::error::HarnessError;
use crate::format::{EPISODE_COLUMNS, EpisodeRow, SUMMARY_COLUMNS, decode_options};
use skillbus_stats::SummaryRow;

/// An open CSV with the positions of the columns it needs.
struct Table<'p> {
    path: &'p Path,
    reader: csv::Reader<File>,
    index: Vec<usize>,
}

impl<'p> Table<'p> {
    fn open(path: &'p Path, columns: &[&'static str]) -> Result<Self, HarnessError> {
        let mut reader = csv::Reader::from_path(path).map_err(|source| HarnessError::Csv {
            path: path.to_owned(),
            source,
        })?;
        let headers = reader
            .headers()
            .map_err(|source| HarnessError::Csv {
                path: path.to_owned(),
                source,
            })?
            .clone();
        let index = columns
            .iter()
            .map(|&col| {
                headers
                    .iter()
                    .position(|h| h.trim() == col)
                    .ok_or(HarnessError::MissingColumn {
                        path: path.to_owned(),
                        column: col,
                    })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            path,
            reader,
            index,
        })
    }

    /// Calls `f` with a field getter for every record.
    fn for_each(
        mut self,
        columns: &[&'static str],
        mut f: impl FnMut(&Field<'_>) -> Result<(), HarnessError>,
    ) -> Result<(), HarnessError> {
        for record in self.reader.records() {
            let record = record.map_err(|source| HarnessError::Csv {
                path: self.path.to_owned(),
                source,
            })?;
            let field = Field {
                path: self.path,
                line: record.position().map_or(0, csv::Position::line),
                record: &record,
                index: &self.index,
                columns,
            };
            f(&field)?;
        }
        Ok(())
    }
}

/// Typed access to the fields of one record.
struct Field<'a> {
    path: &'a Path,
    line: u64,
    record: &'a csv::StringRecord,
    index: &'a [usize],
    columns: &'a [&'static str],
}

impl Field<'_> {
    fn raw(&self, i: usize) -> Result<&str, HarnessError> {
        self.record
            .get(self.index[i])
            .ok_or_else(|| self.error(i, "missing field".to_owned()))
    }

    fn error(&self, i: usize, message: String) -> HarnessError {
        HarnessError::Parse {
            path: self.path.to_owned(),
            line: self.line,
            column: self.columns[i],
            message,
        }
    }

    fn parse<T: FromStr>(&self, i: usize, what: &str) -> Result<T, HarnessError> {
        let s = self.raw(i)?.trim();
        s.parse()
            .map_err(|_| self.error(i, format!("{s:?} is not {what}")))
    }
}

/// Reads a summary CSV (`condition, episode, n, mean, sd, ci95`).
///
/// # Errors
/// The file cannot be read, lacks a column, or holds a malformed value (the error names the
/// file, line and column).
pub fn read_summary(path: impl AsRef<Path>) -> Result<Vec<SummaryRow>, HarnessError> {
    let path = path.as_ref();
    let mut rows = Vec::new();
    Table::open(path, &SUMMARY_COLUMNS)?.for_each(&SUMMARY_COLUMNS, |f| {
        rows.push(SummaryRow {
            condition: f.raw(0)?.to_owned(),
            episode: f.parse(1, "an episode index")?,
            n: f.parse(2, "a count")?,
            mean: f.parse(3, "a number")?,
            sd: f.parse(4, "a number")?,
            ci95: f.parse(5, "a number")?,
        });
        Ok(())
    })?;
    Ok(rows)
}

/// Reads a per-episode CSV (`condition, run, seed, episode, return, steps, options`).
///
/// # Errors
/// As [`read_summary`].
pub fn read_episodes(path: impl AsRef<Path>) -> Result<Vec<EpisodeRow>, HarnessError> {
    let path = path.as_ref();
    let mut rows = Vec::new();
    Table::open(path, &EPISODE_COLUMNS)?.for_each(&EPISODE_COLUMNS, |f| {
        rows.push(EpisodeRow {
            condition: f.raw(0)?.to_owned(),
            run: f.parse(1, "a run index")?,
            seed: f.parse(2, "a seed")?,
            episode: f.parse(3, "an episode index")?,
            ret: f.parse(4, "a number")?,
            steps: f.parse(5, "a step count")?,
            options_used: decode_options(f.raw(6)?).map_err(|m| f.error(6, m))?,
        });
        Ok(())
    })?;
    Ok(rows)
}

/// Whether `path` is a readable CSV whose header has every summary column (how reports find
/// harness results).
#[must_use]
pub fn is_summary_csv(path: impl AsRef<Path>) -> bool {
    let path = path.as_ref();
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        && Table::open(path, &SUMMARY_COLUMNS).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::SUMMARY_FILE;
    use crate::run_experiment;
    use crate::{Condition, EpisodeRecord, HarnessConfig, Progress, RunContext};

    fn learner(ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)) -> Result<(), std::io::Error> {
        for e in 0..ctx.episodes {
            let ret = if e == 1 {
                f64::NAN
            } else {
                (ctx.seed % 977) as f64 * 0.1 - e as f64
            };
            emit(EpisodeRecord::new(ret, e as u64).with_options(vec![
                ("o1".to_owned(), 3),
                ("go;to:door".to_owned(), e as u32),
            ]));
        }
        Ok(())
    }

    #[test]
    fn written_files_read_back_identically() {
        let dir = tempfile::tempdir().unwrap();
        let conds = [
            Condition::from_fn("flat", learner),
            Condition::from_fn("chaining", learner),
        ];
        let cfg = HarnessConfig::new(3, 4)
            .base_seed(5)
            .progress(Progress::Hidden);
        let result = run_experiment(&conds, &cfg).unwrap();
        let written = result.write_csv(dir.path().join("exp")).unwrap();
        assert_eq!(
            written.episodes,
            vec![
                dir.path().join("exp/flat.csv"),
                dir.path().join("exp/chaining.csv")
            ]
        );
        assert_eq!(written.summary, dir.path().join("exp").join(SUMMARY_FILE));

        let flat = read_episodes(&written.episodes[0]).unwrap();
        let want = result.conditions[0].rows();
        assert_eq!(flat.len(), 12);
        for (got, want) in flat.iter().zip(&want) {
            // NaN != NaN, so compare bits.
            assert_eq!(got.ret.to_bits(), want.ret.to_bits());
            assert_eq!(
                (
                    &got.condition,
                    got.run,
                    got.seed,
                    got.episode,
                    got.steps,
                    &got.options_used
                ),
                (
                    &want.condition,
                    want.run,
                    want.seed,
                    want.episode,
                    want.steps,
                    &want.options_used
                )
            );
        }
        let summary = read_summary(&written.summary).unwrap();
        let want = result.summary();
        assert_eq!(summary.len(), 8);
        for (got, want) in summary.iter().zip(&want) {
            assert_eq!(
                (&got.condition, got.episode, got.n),
                (&want.condition, want.episode, want.n)
            );
            for (g, w) in [
                (got.mean, want.mean),
                (got.sd, want.sd),
                (got.ci95, want.ci95),
            ] {
                assert_eq!(g.to_bits(), w.to_bits());
            }
        }
        assert!(
            summary[1].mean.is_nan(),
            "a NaN return stays NaN in the summary"
        );
        assert!(is_summary_csv(&written.summary));
        assert!(!is_summary_csv(&written.episodes[0]));
    }

    #[test]
    fn headers_are_the_documented_columns() {
        let dir = tempfile::tempdir().unwrap();
        let conds = [Condition::from_fn("flat", learner)];
        let cfg = HarnessConfig::new(1, 1).progress(Progress::Hidden);
        let w = run_experiment(&conds, &cfg)
            .unwrap()
            .write_csv(dir.path())
            .unwrap();
        let episodes = std::fs::read_to_string(&w.episodes[0]).unwrap();
        let seed = crate::run_seed(0, 0);
        let ret = (seed % 977) as f64 * 0.1;
        assert_eq!(
            episodes,
            format!(
                "condition,run,seed,episode,return,steps,options\n\
                 flat,0,{seed},0,{ret},0,o1:3;go%3Bto%3Adoor:0\n"
            )
        );
        let summary = std::fs::read_to_string(&w.summary).unwrap();
        assert_eq!(
            summary,
            format!("condition,episode,n,mean,sd,ci95\nflat,0,1,{ret},NaN,NaN\n")
        );
    }

    #[test]
    fn columns_are_found_by_name_and_extras_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        std::fs::write(
            &p,
            "note,ci95,sd,mean,n,episode,condition\nx,0.5,1,-3.5,10,7,flat\n",
        )
        .unwrap();
        let rows = read_summary(&p).unwrap();
        assert_eq!(
            rows,
            vec![SummaryRow {
                condition: "flat".to_owned(),
                episode: 7,
                n: 10,
                mean: -3.5,
                sd: 1.0,
                ci95: 0.5
            }]
        );
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        std::fs::write(&p, "condition,episode,n,mean,sd\nflat,0,1,2,3\n").unwrap();
        let e = read_summary(&p).unwrap_err().to_string();
        assert!(e.contains("s.csv") && e.contains("\"ci95\""), "{e}");

        std::fs::write(
            &p,
            "condition,episode,n,mean,sd,ci95\nflat,0,1,2,3,4\nflat,1,1,abc,3,4\n",
        )
        .unwrap();
        let e = read_summary(&p).unwrap_err().to_string();
        assert!(
            e.contains("line 3") && e.contains("\"mean\"") && e.contains("\"abc\""),
            "{e}"
        );

        let q = dir.path().join("e.csv");
        std::fs::write(
            &q,
            "condition,run,seed,episode,return,steps,options\nf,0,1,0,1.5,3,o1\n",
        )
        .unwrap();
        let e = read_episodes(&q).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("\"options\""), "{e}");

        let e = read_summary(dir.path().join("missing.csv")).unwrap_err();
        assert!(matches!(e, HarnessError::Csv { .. }));
        assert!(e.to_string().contains("missing.csv"));
    }
}
