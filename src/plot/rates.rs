//! Per-source collection rates (items per minute) from a run's `trajectories.csv`, whose
//! `collected[j]` columns are cumulative counts (scenarios with `items`): for each run,
//! the items delivered over each sampling interval divided by its length, at the
//! interval's end; then per condition and time the mean over the runs with a 95 %
//! interval (normal approximation, as `series.csv`'s bands). They become series rows
//! named `collection_rate[j]`, which the default plots draw with their bands.

use super::folder::SeriesRow;

/// The name of the rate series of source column `collected...`.
fn rate_name(column: &str) -> String {
    format!("collection_rate{}", &column["collected".len()..])
}

/// One run's cumulative counts: (condition, swept, replicate) -> times and counts per column.
struct Run {
    condition: usize,
    swept: Vec<f64>,
    replicate: i64,
    times: Vec<f64>,
    /// `counts[c][k]`: column c at time k.
    counts: Vec<Vec<f64>>,
}

/// The rate rows of `trajectories.csv` (none when it has no `collected` column); `swept`
/// columns lie between `condition` and `replicate`.
pub fn rates(text: &str) -> Result<Vec<SeriesRow>, String> {
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| e.to_string())?
        .iter()
        .map(str::to_string)
        .collect();
    let columns: Vec<(usize, &str)> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| *h == "collected" || h.starts_with("collected["))
        .map(|(i, h)| (i, h.as_str()))
        .collect();
    if columns.is_empty() {
        return Ok(vec![]);
    }
    let rep = header
        .iter()
        .position(|h| h == "replicate")
        .ok_or("no `replicate` column")?;
    let runs = read_runs(&mut r, rep, &columns)?;
    let names: Vec<String> = columns.iter().map(|(_, c)| rate_name(c)).collect();
    Ok(summarise(&runs, &names))
}

fn read_runs(
    r: &mut csv::Reader<&[u8]>,
    rep: usize,
    columns: &[(usize, &str)],
) -> Result<Vec<Run>, String> {
    let mut runs: Vec<Run> = vec![];
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| e.to_string())?;
        let num = |i: usize| {
            rec.get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| format!("row {} has no number in column {}", line + 2, i + 1))
        };
        let condition = num(0)? as usize;
        let replicate = num(rep)? as i64;
        let swept = (1..rep).map(num).collect::<Result<Vec<_>, _>>()?;
        let time = num(rep + 1)?;
        let same = runs
            .last()
            .is_some_and(|l| l.condition == condition && l.replicate == replicate);
        if !same {
            runs.push(Run {
                condition,
                swept,
                replicate,
                times: vec![],
                counts: vec![vec![]; columns.len()],
            });
        }
        let run = runs.last_mut().expect("just pushed");
        run.times.push(time);
        for (c, (i, _)) in columns.iter().enumerate() {
            run.counts[c].push(num(*i)?);
        }
    }
    Ok(runs)
}

/// Per condition, column and interval end: the mean rate over the runs that reached it.
fn summarise(runs: &[Run], names: &[String]) -> Vec<SeriesRow> {
    let mut out = vec![];
    let mut start = 0;
    while start < runs.len() {
        let end = start
            + runs[start..]
                .iter()
                .take_while(|r| r.condition == runs[start].condition)
                .count();
        let group = &runs[start..end];
        let longest = group.iter().map(|r| r.times.len()).max().unwrap_or(0);
        for k in 1..longest {
            for (c, name) in names.iter().enumerate() {
                let per_run: Vec<f64> = group
                    .iter()
                    .filter(|r| r.times.len() > k)
                    .map(|r| {
                        let dt = (r.times[k] - r.times[k - 1]) / 60.0;
                        (r.counts[c][k] - r.counts[c][k - 1]) / dt
                    })
                    .filter(|v| v.is_finite())
                    .collect();
                if let Some(row) = row(&group[0], k, name, &per_run) {
                    out.push(row);
                }
            }
        }
        start = end;
    }
    out
}

/// The mean and normal 95 % interval of `values` (no interval for a single run).
fn row(run: &Run, k: usize, name: &str, values: &[f64]) -> Option<SeriesRow> {
    let n = values.len() as f64;
    if values.is_empty() {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n;
    let ci = (values.len() > 1).then(|| {
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let half = 1.96 * (var / n).sqrt();
        (mean - half, mean + half)
    });
    Some(SeriesRow {
        condition: run.condition,
        swept: run.swept.clone(),
        time: run.times[k],
        name: name.to_string(),
        mean,
        ci,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two runs delivering 2 and 4 items in the first minute, 0 and 2 in the next
    /// (sampled every 30 s): rates 4 and 8, then 0 and 4 items per minute.
    #[test]
    fn rates_are_items_per_minute_over_each_interval_with_a_band() {
        let text = "condition,n,replicate,time,x,collected[1]\n\
                    1,5,0,0,0,0\n1,5,0,30,0,2\n1,5,0,60,0,2\n\
                    1,5,1,0,0,0\n1,5,1,30,0,4\n1,5,1,60,0,6\n";
        let rows = rates(text).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].name, "collection_rate[1]");
        assert_eq!((rows[0].time, rows[0].mean), (30.0, 6.0));
        assert_eq!((rows[1].time, rows[1].mean), (60.0, 2.0));
        assert_eq!(rows[0].swept, vec![5.0]);
        // sd of (4, 8) is 2 sqrt 2; half-width 1.96 * 2 sqrt 2 / sqrt 2 = 3.92.
        let (lo, hi) = rows[0].ci.unwrap();
        assert!(
            (lo - 2.08).abs() < 1e-12 && (hi - 9.92).abs() < 1e-12,
            "{lo} {hi}"
        );
    }

    #[test]
    fn a_file_without_collected_columns_has_no_rates() {
        assert!(
            rates("condition,replicate,time,x\n1,0,0,1\n")
                .unwrap()
                .is_empty()
        );
    }
}
