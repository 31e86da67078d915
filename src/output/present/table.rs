//! The fleet table printed at the end of a run: every row when there are few, otherwise one line
//! per aircraft x mission x landing with the spread over its cases.

use polars::prelude::*;
use std::fmt::Write as _;

/// Rows the report draws as an HTML table (`Shown` holds them all); beyond, the grouped text
/// table.
pub const HTML_ROWS: usize = 200;

/// Rows printed one by one up to this many; beyond, the grouped view.
pub const FULL_ROWS: usize = 40;

fn strs(df: &DataFrame, name: &str) -> Vec<Option<String>> {
    match df.column(name).and_then(|c| c.str().cloned()) {
        Ok(ca) => ca.iter().map(|v| v.map(str::to_string)).collect(),
        Err(_) => vec![None; df.height()],
    }
}

fn nums(df: &DataFrame, name: &str) -> Vec<Option<f64>> {
    match df.column(name).and_then(|c| c.cast(&DataType::Float64)).and_then(|c| c.f64().cloned()) {
        Ok(ca) => ca.iter().collect(),
        Err(_) => vec![None; df.height()],
    }
}

fn num(v: Option<f64>, p: usize) -> String {
    v.map_or("-".to_string(), |v| format!("{v:.p$}"))
}

/// Failed rows listed by name in the report (every failure is counted).
pub const FAILURES_LISTED: usize = 100;

/// What a person is shown of a fleet table, gathered a frame at a time so that a million rows
/// are not held: every row while there are at most `HTML_ROWS`, and always the grouped
/// view (one line per aircraft x mission x landing) and the failures.
#[derive(Default)]
pub struct Shown {
    pub rows: usize,
    /// Every row, while the table has at most `HTML_ROWS`.
    pub full: Option<DataFrame>,
    /// In order of first appearance.
    groups: Vec<Group>,
    /// The first `FAILURES_LISTED` failed rows: aircraft, case, reason.
    pub failures: Vec<[String; 3]>,
    pub failed: usize,
}

/// One aircraft x mission x landing: its cases, failures, and the spread over the rest.
struct Group {
    key: [String; 3],
    cases: usize,
    failed: usize,
    /// Ranges of the cases that did not fail (for the median).
    ranges: Vec<f64>,
    cruise: (Option<f64>, Option<f64>),
    peak: Option<f64>,
}

fn min(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, y) => x.or(y),
    }
}

fn max(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, y) => x.or(y),
    }
}

/// The median of values (the mean of the two middle ones for an even count); None if empty.
fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

impl Shown {
    /// What is shown of a whole fleet table.
    pub fn of(df: &DataFrame) -> Result<Shown, String> {
        let mut s = Shown::default();
        s.add(df)?;
        Ok(s)
    }

    /// Adds fleet rows (in table order).
    pub fn add(&mut self, df: &DataFrame) -> Result<(), String> {
        self.rows += df.height();
        self.full = match self.full.take() {
            _ if self.rows > HTML_ROWS => None,
            Some(mut f) => {
                f.vstack_mut(df).map_err(|e| e.to_string())?;
                Some(f)
            }
            None if self.rows == df.height() => Some(df.clone()),
            None => None,
        };
        let (a, m, l, st) = (strs(df, "aircraft"), strs(df, "mission"), strs(df, "landing"), strs(df, "status"));
        let (case, reason) = (strs(df, "case"), strs(df, "reason"));
        let (range, cruise, peak) = (nums(df, "range_km"), nums(df, "cruise_power_kw"), nums(df, "peak_power_kw"));
        let text = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
        for i in 0..df.height() {
            let key = [text(&a[i]), text(&m[i]), text(&l[i])];
            let g = match self.groups.iter().position(|g| g.key == key) {
                Some(k) => &mut self.groups[k],
                None => {
                    self.groups.push(Group {
                        key,
                        cases: 0,
                        failed: 0,
                        ranges: Vec::new(),
                        cruise: (None, None),
                        peak: None,
                    });
                    self.groups.last_mut().expect("just pushed")
                }
            };
            g.cases += 1;
            if st[i].as_deref() == Some("failed") {
                g.failed += 1;
                self.failed += 1;
                if self.failures.len() < FAILURES_LISTED {
                    let r = reason[i].clone().unwrap_or_default();
                    self.failures.push([a[i].clone().unwrap_or_default(), case[i].clone().unwrap_or_default(), r]);
                }
                continue;
            }
            g.ranges.extend(range[i]);
            g.cruise = (min(g.cruise.0, cruise[i]), max(g.cruise.1, cruise[i]));
            g.peak = max(g.peak, peak[i]);
        }
        Ok(())
    }
}

/// The table as text: every row up to `FULL_ROWS`, beyond it the grouped view.
pub fn render(shown: &Shown) -> String {
    match &shown.full {
        Some(df) if shown.rows <= FULL_ROWS => full(df),
        _ => grouped(shown),
    }
}

fn full(df: &DataFrame) -> String {
    let (a, c, m, l, st, re) = (
        strs(df, "aircraft"),
        strs(df, "case"),
        strs(df, "mission"),
        strs(df, "landing"),
        strs(df, "status"),
        strs(df, "reason"),
    );
    let cols = [
        "hover_power_kw",
        "cruise_power_kw",
        "peak_power_kw",
        "total_energy_kwh",
        "noncruise_energy_kwh",
        "cruise_energy_share",
        "range_km",
    ];
    let v: Vec<Vec<Option<f64>>> = cols.iter().map(|n| nums(df, n)).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:<12} {:<8} {:<13} {:>9} {:>10} {:>9} {:>10} {:>13} {:>7} {:>9}  status",
        "aircraft",
        "case",
        "mission",
        "landing",
        "hover_kW",
        "cruise_kW",
        "peak_kW",
        "energy_kWh",
        "noncruise_kWh",
        "cruise%",
        "range_km"
    );
    for i in 0..df.height() {
        let reason = re[i].clone().unwrap_or_default();
        let _ = writeln!(
            s,
            "{:<24} {:<12} {:<8} {:<13} {:>9} {:>10} {:>9} {:>10} {:>13} {:>7} {:>9}  {}{}",
            a[i].as_deref().unwrap_or("-"),
            c[i].as_deref().unwrap_or("-"),
            m[i].as_deref().unwrap_or("-"),
            l[i].as_deref().unwrap_or("-"),
            num(v[0][i], 1),
            num(v[1][i], 1),
            num(v[2][i], 1),
            num(v[3][i], 1),
            num(v[4][i], 1),
            num(v[5][i].map(|x| 100.0 * x), 1),
            num(v[6][i], 1),
            st[i].as_deref().unwrap_or("-"),
            if reason.is_empty() { String::new() } else { format!(": {reason}") }
        );
    }
    s
}

fn grouped(shown: &Shown) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:<8} {:<13} {:>6} {:>6} {:>10} {:>12} {:>10} {:>11} {:>11} {:>9}",
        "aircraft",
        "mission",
        "landing",
        "cases",
        "failed",
        "range_min",
        "range_median",
        "range_max",
        "cruise_min",
        "cruise_max",
        "peak_max"
    );
    for g in &shown.groups {
        let spread = (g.ranges.iter().copied().reduce(f64::min), g.ranges.iter().copied().reduce(f64::max));
        let _ = writeln!(
            s,
            "{:<24} {:<8} {:<13} {:>6} {:>6} {:>10} {:>12} {:>10} {:>11} {:>11} {:>9}",
            g.key[0],
            g.key[1],
            g.key[2],
            g.cases,
            g.failed,
            num(spread.0, 1),
            num(median(g.ranges.clone()), 1),
            num(spread.1, 1),
            num(g.cruise.0, 1),
            num(g.cruise.1, 1),
            num(g.peak, 1)
        );
    }
    let _ =
        writeln!(s, "(ranges in km, powers in kW, over the cases that did not fail; every row is in fleet.parquet)");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(aircraft: &str, ranges: &[Option<f64>], status: &[&str]) -> DataFrame {
        let n = ranges.len();
        df!(
            "aircraft" => vec![aircraft; n],
            "case" => (0..n).map(|i| format!("c{i}")).collect::<Vec<_>>(),
            "mission" => vec!["main"; n],
            "landing" => vec!["vertical"; n],
            "status" => status.to_vec(),
            "reason" => status.iter().map(|s| (*s == "failed").then_some("no_trim")).collect::<Vec<_>>(),
            "range_km" => ranges.to_vec(),
            "cruise_power_kw" => ranges.iter().map(|r| r.map(|x| 2.0 * x)).collect::<Vec<_>>(),
            "peak_power_kw" => ranges.iter().map(|r| r.map(|x| 3.0 * x)).collect::<Vec<_>>(),
        )
        .unwrap()
    }

    #[test]
    fn the_grouped_view_gathered_frame_by_frame_is_the_whole_tables() {
        // Four ok ranges 1, 2, 3, 10 (median 2.5) and a failed row whose range is left out,
        // given in two frames and in one.
        let a = rows("a", &[Some(3.0), Some(1.0), None], &["ok", "ok", "failed"]);
        let b = rows("a", &[Some(10.0), Some(2.0)], &["ok", "warning"]);
        let mut two = Shown::default();
        two.add(&a).unwrap();
        two.add(&b).unwrap();
        let mut all = a.clone();
        all.vstack_mut(&b).unwrap();
        let one = Shown::of(&all).unwrap();
        assert_eq!(grouped(&two), grouped(&one));
        let line = grouped(&two).lines().nth(1).unwrap().to_string();
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cells, ["a", "main", "vertical", "5", "1", "1.0", "2.5", "10.0", "2.0", "20.0", "30.0"]);
        assert_eq!((two.failed, two.failures.len()), (1, 1));
        assert_eq!(two.failures[0], ["a".to_string(), "c2".into(), "no_trim".into()]);
        assert_eq!(two.full.as_ref().map(|f| f.height()), Some(5), "few rows: every row kept");
    }

    #[test]
    fn past_the_html_rows_only_the_grouped_view_is_kept() {
        let n = HTML_ROWS + 1;
        let mut s = Shown::default();
        for _ in 0..n {
            s.add(&rows("a", &[Some(1.0)], &["ok"])).unwrap();
        }
        assert!(s.full.is_none());
        assert_eq!(s.rows, n);
        assert!(render(&s).contains("range_median"));
    }
}
