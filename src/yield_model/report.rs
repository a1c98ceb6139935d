//! What `swarm yield fit` and `swarm yield map` print and write: the fitted sources as a
//! text table and as CSV (the parameter-table layout, so `map` reads it back), and the
//! map's best shares per worker count.

use super::fit::{Estimate, Fit};
use super::map::{Grid, best_allocation, best_share};
use super::source::{Congestion, Source, peak};
use std::fmt::Write as _;

/// One fitted source.
#[derive(Clone, Debug)]
pub struct SourceFit {
    pub id: u32,
    /// d_j, in m.
    pub distance: f64,
    pub fit: Fit,
}

impl SourceFit {
    /// The source as the yield model uses it (quality 1: the fit does not see qualities).
    pub fn source(&self) -> Source {
        Source {
            id: self.id,
            quality: 1.0,
            distance: self.distance,
            beta: self.fit.beta.value,
            t0: self.fit.t0.value,
            kappa: self.fit.kappa.value,
            n_crit: self.fit.n_crit,
        }
    }
}

/// The fits as a text table, a row per source.
pub fn fit_text(fits: &[SourceFit]) -> String {
    let mut out = String::from(
        "source  d (m)  N_crit  beta                 T_0 (s)                  kappa                kappa/N_crit             R2_GoF  pairs  peak: robots, items/min\n",
    );
    for s in fits {
        let f = &s.fit;
        let peak =
            peak(&s.source()).map_or("none".into(), |(n, y)| format!("{}, {}", sig(n), sig(y)));
        let _ = writeln!(
            out,
            "{:<7} {:<6} {:<7} {:<20} {:<24} {:<20} {:<24} {:<7} {:<6} {peak}",
            s.id,
            sig(s.distance),
            sig(f.n_crit),
            pm(f.beta),
            pm(f.t0),
            pm(f.kappa),
            pm(f.kappa_per_ncrit()),
            format!("{:.4}", f.r2),
            f.points,
        );
    }
    out.push_str(
        "(± one standard error; N_crit is given, not fitted: only kappa/N_crit is identified)\n",
    );
    out
}

/// The fits as CSV, in the parameter-table layout plus standard errors and diagnostics.
pub fn fit_csv(fits: &[SourceFit]) -> String {
    let mut out = String::from(
        "source,distance_m,n_crit,beta,beta_se,t0_s,t0_s_se,kappa,kappa_se,kappa_per_ncrit,kappa_per_ncrit_se,r2_gof,pairs,sigma_items_per_minute,peak_robots,peak_items_per_minute\n",
    );
    for s in fits {
        let f = &s.fit;
        let k = f.kappa_per_ncrit();
        let (pn, py) = peak(&s.source()).map_or((String::new(), String::new()), |(n, y)| {
            (n.to_string(), y.to_string())
        });
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{pn},{py}",
            s.id,
            s.distance,
            f.n_crit,
            f.beta.value,
            f.beta.se,
            f.t0.value,
            f.t0.se,
            f.kappa.value,
            f.kappa.se,
            k.value,
            k.se,
            f.r2,
            f.points,
            f.sigma
        );
    }
    out
}

/// For each of `counts`: the best share on A_1 when that many robots work, and the best
/// allocation of a swarm of that size (how many of them work, and their share): a text
/// table.
pub fn best_text(
    sources: &[Source; 2],
    grid: Grid,
    counts: &[u32],
    congestion: Congestion,
) -> String {
    let mut out = String::from(
        "S        all S working: share on A_1, R     best allocation of S: workers, share on A_1, R\n",
    );
    for &size in counts {
        let (x, r) = best_share(sources, grid.shares, size as f64, congestion);
        let (w, bx, br) = best_allocation(sources, grid, size, congestion);
        let all = format!("{}, {}", sig(x), sig(r));
        let _ = writeln!(out, "{size:<8} {all:<34} {w}, {}, {}", sig(bx), sig(br));
    }
    out.push_str(
        "(R in 1/m^2; shares on the --shares grid, worker counts on the --workers-step grid)\n",
    );
    out
}

/// `value ± se`, each to 4 significant digits.
fn pm(e: Estimate) -> String {
    format!("{} ± {}", sig(e.value), sig(e.se))
}

/// A number to 4 significant digits, without trailing zeros (0.0004, 1.035, 213.4), in
/// scientific notation outside [1e-4, 1e6).
pub fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if !(1e-4..1e6).contains(&v.abs()) {
        return format!("{v:.3e}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn numbers_show_four_significant_digits() {
        assert_eq!(sig(0.00041234), "0.0004123");
        assert_eq!(sig(1.035), "1.035");
        assert_eq!(sig(213.449), "213.4");
        assert_eq!(sig(12345.6), "12346");
        assert_eq!(sig(0.5), "0.5");
        assert_eq!(sig(1e300), "1.000e300");
        assert_eq!(sig(-0.0000323), "-3.230e-5");
    }
}
