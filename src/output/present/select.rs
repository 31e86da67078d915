//! `--rerun-select`: which cases a recording holds. A comma-separated union of picks: an
//! aircraft or case id or a glob over them (`s4-*`), `failed` (the cases that failed), and
//! `best:N:COLUMN` / `worst:N:COLUMN` (the N cases with the highest / lowest value of a numeric
//! fleet column over their main missions, `range_km` say). Ids and `failed` are decided as the
//! run streams; ranks once the whole fleet is known, then those cases are flown again (a case is
//! computed the same way every time) and recorded.

/// Recordings of more cases than this need a selection.
pub const RECORD_ALL_MAX: usize = 32;

/// One pick.
#[derive(Debug, Clone, PartialEq)]
pub enum Pick {
    /// An aircraft or case id, or a glob over them.
    Id(String),
    Failed,
    /// (highest first?, N, column).
    Rank {
        highest: bool,
        n: usize,
        column: String,
    },
}

/// A parsed `--rerun-select`.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    pub picks: Vec<Pick>,
}

impl Selection {
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut picks = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let pick = match part.split(':').collect::<Vec<_>>().as_slice() {
                ["failed"] => Pick::Failed,
                [which @ ("best" | "worst"), n, column] => {
                    let n: usize = n.parse().map_err(|_| format!("{part:?}: N must be a whole number"))?;
                    if n == 0 || column.is_empty() {
                        return Err(format!("{part:?}: give best:N:COLUMN with N >= 1, e.g. best:5:range_km"));
                    }
                    Pick::Rank { highest: *which == "best", n, column: column.to_string() }
                }
                [id] => {
                    glob::Pattern::new(id).map_err(|e| format!("{part:?}: not a glob: {e}"))?;
                    Pick::Id(id.to_string())
                }
                _ => {
                    return Err(format!(
                        "{part:?}: a pick is an id or glob, `failed`, `best:N:COLUMN` or `worst:N:COLUMN`"
                    ))
                }
            };
            picks.push(pick);
        }
        if picks.is_empty() {
            return Err("empty selection".into());
        }
        Ok(Selection { picks })
    }

    /// Whether a case is recorded as the run streams.
    pub fn streams(&self, aircraft: &str, case: &str, failed: bool) -> bool {
        self.picks.iter().any(|p| match p {
            Pick::Id(g) => glob::Pattern::new(g).is_ok_and(|g| g.matches(aircraft) || g.matches(case)),
            Pick::Failed => failed,
            Pick::Rank { .. } => false,
        })
    }

    /// Whether some pick needs the whole fleet.
    pub fn ranks(&self) -> bool {
        self.picks.iter().any(|p| matches!(p, Pick::Rank { .. }))
    }

    /// The case ids the ranks pick from `(case, value)` pairs of main missions that flew (a case
    /// with several landings counts with its best value for `best`, its worst for `worst`).
    pub fn ranked(&self, rows: &[(String, f64)], column: &str) -> Vec<String> {
        let mut out = Vec::new();
        for p in &self.picks {
            let Pick::Rank { highest, n, column: c } = p else { continue };
            if c != column {
                continue;
            }
            let mut by: std::collections::BTreeMap<&str, f64> = Default::default();
            for (case, v) in rows.iter().filter(|r| r.1.is_finite()) {
                let e = by.entry(case.as_str()).or_insert(*v);
                *e = if *highest { e.max(*v) } else { e.min(*v) };
            }
            let mut v: Vec<(&str, f64)> = by.into_iter().collect();
            // Ties by case id, so the pick does not depend on the order rows came in.
            v.sort_by(|a, b| if *highest { b.1.total_cmp(&a.1) } else { a.1.total_cmp(&b.1) }.then(a.0.cmp(b.0)));
            out.extend(v.into_iter().take(*n).map(|(c, _)| c.to_string()));
        }
        out
    }

    /// Checks the selection against the run before anything is flown: every rank's column is
    /// one of the fleet table's `numeric` columns, and every id or glob matches an aircraft or a
    /// case of the run (`matches`).
    pub fn check(&self, numeric: &[String], matches: impl Fn(&glob::Pattern) -> bool) -> Result<(), String> {
        for p in &self.picks {
            match p {
                Pick::Rank { column, .. } if !numeric.contains(column) => {
                    let near = numeric.iter().find(|c| c.eq_ignore_ascii_case(column));
                    let hint = match near {
                        Some(c) => format!("did you mean {c:?}?"),
                        None => format!("one of {}", numeric.join(", ")),
                    };
                    return Err(format!(
                        "--rerun-select: {column:?} is not a numeric column of fleet.parquet to rank by: {hint}"
                    ));
                }
                Pick::Id(g) => {
                    let pattern = glob::Pattern::new(g).map_err(|e| format!("--rerun-select {g:?}: {e}"))?;
                    if !matches(&pattern) {
                        return Err(format!("--rerun-select: {g:?} matches no aircraft or case of this run"));
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The most cases this selection can record out of `cases` (aircraft id, case id): those its
    /// ids and globs match, every case where it picks `failed` (which fail is not known before),
    /// and N per rank.
    pub fn most_recorded<'a>(&self, cases: impl Iterator<Item = (&'a str, &'a str)>) -> usize {
        let ranked: usize = self.picks.iter().map(|p| if let Pick::Rank { n, .. } = p { *n } else { 0 }).sum();
        let any_failed = self.picks.contains(&Pick::Failed);
        let streamed = cases.filter(|(a, c)| any_failed || self.streams(a, c, false)).count();
        streamed.saturating_add(ranked)
    }

    /// The columns the ranks read.
    pub fn columns(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for p in &self.picks {
            if let Pick::Rank { column, .. } = p {
                if !v.contains(column) {
                    v.push(column.clone());
                }
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_parse_and_rank() {
        let s = Selection::parse("s4-*, failed, best:2:range_km").unwrap();
        assert!(s.streams("s4-like", "abc", false) && s.streams("x", "y", true) && !s.streams("x", "y", false));
        let rows = vec![("a".to_string(), 3.0), ("b".into(), 5.0), ("a".into(), 6.0), ("c".into(), 1.0)];
        assert_eq!(s.ranked(&rows, "range_km"), ["a", "b"], "a's best landing is 6");
        let w = Selection::parse("worst:1:range_km").unwrap();
        assert_eq!(w.ranked(&rows, "range_km"), ["c"]);
        for bad in ["best:0:range_km", "best:x:range_km", "top:3", ""] {
            assert!(Selection::parse(bad).is_err(), "{bad}");
        }
    }
}
