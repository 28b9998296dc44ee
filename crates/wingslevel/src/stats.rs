//! Summary statistics as in the paper's tables: mean, population standard deviation and
//! RMS of one series ([`Stats`]), streamed ([`Welford`]) and per segment label and overall
//! ([`GroupedAccumulator`], [`grouped_stats`]).

use crate::error::{Error, Result};
use crate::image::Convention;

/// Summary statistics as in the paper's tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Number of samples.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Population standard deviation (divides by `n`), 1 sigma.
    pub std: f64,
    /// Root mean square, `sqrt(mean^2 + std^2)`.
    pub rms: f64,
}

impl Stats {
    /// Statistics of a slice (two-pass with a compensation term). Errors on an empty slice
    /// or a non-finite value.
    pub fn from_slice(values: &[f64]) -> Result<Stats> {
        if values.is_empty() {
            return Err(Error::argument("values", "[]", "at least one sample"));
        }
        if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::argument(
                &format!("values[{i}]"),
                v,
                "a finite sample",
            ));
        }
        let n = values.len() as f64;
        let mean0 = values.iter().sum::<f64>() / n;
        let (mut s1, mut s2) = (0.0, 0.0);
        for &v in values {
            let d = v - mean0;
            s1 += d;
            s2 += d * d;
        }
        let mean = mean0 + s1 / n;
        let var = ((s2 - s1 * s1 / n) / n).max(0.0);
        Stats::from_moments(values.len(), mean, var)
    }

    fn from_moments(n: usize, mean: f64, var: f64) -> Result<Stats> {
        let std = var.max(0.0).sqrt();
        let rms = mean.hypot(std);
        if mean.is_finite() && std.is_finite() && rms.is_finite() {
            Ok(Stats { n, mean, std, rms })
        } else {
            Err(Error::argument(
                "values",
                format!("mean {mean}, std {std}"),
                "samples whose statistics are finite",
            ))
        }
    }

    /// Sample (Bessel-corrected, `n - 1`) standard deviation, for comparison with tools
    /// that report it; `None` for a single sample.
    pub fn sample_std(&self) -> Option<f64> {
        (self.n >= 2).then(|| self.std * (self.n as f64 / (self.n - 1) as f64).sqrt())
    }

    /// The same statistics in another sign convention: the mean flips between
    /// [`Convention::RightPositive`] and [`Convention::Paper`]; std and RMS do not.
    pub fn in_convention(self, conv: Convention) -> Stats {
        Stats {
            mean: conv.from_right_positive(self.mean),
            ..self
        }
    }
}

/// Streaming mean and variance (Welford), allocation-free, for per-step use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Welford {
    n: usize,
    mean: f64,
    m2: f64,
}

impl Welford {
    /// An empty accumulator.
    pub const fn new() -> Self {
        Welford {
            n: 0,
            mean: 0.0,
            m2: 0.0,
        }
    }

    /// Add one sample. A non-finite sample poisons the accumulator and makes
    /// [`Welford::stats`] return an error.
    #[inline]
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Merge another accumulator into this one (Chan et al.).
    pub fn merge(&mut self, other: &Welford) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let (na, nb) = (self.n as f64, other.n as f64);
        let n = na + nb;
        let d = other.mean - self.mean;
        self.mean += d * nb / n;
        self.m2 += other.m2 + d * d * na * nb / n;
        self.n += other.n;
    }

    /// Number of samples pushed.
    #[inline]
    pub fn count(&self) -> usize {
        self.n
    }

    /// Statistics so far; errors when empty or when a non-finite sample was pushed.
    pub fn stats(&self) -> Result<Stats> {
        if self.n == 0 {
            return Err(Error::argument("values", "[]", "at least one sample"));
        }
        Stats::from_moments(self.n, self.mean, self.m2 / self.n as f64)
    }
}

/// Statistics per segment label and over the whole set.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupedStats {
    /// Over all samples.
    pub all: Stats,
    /// Per label that occurs, sorted by label.
    pub by_label: Vec<(u8, Stats)>,
}

impl GroupedStats {
    /// Statistics of one label, if it occurred.
    pub fn label(&self, label: u8) -> Option<Stats> {
        self.by_label
            .iter()
            .find(|(l, _)| *l == label)
            .map(|(_, s)| *s)
    }
}

/// Streaming per-label accumulator (labels are `u8` segment kinds, e.g. line / fillet /
/// orbit, numbered by the caller). Fixed size, no allocation while pushing.
#[derive(Debug, Clone)]
pub struct GroupedAccumulator {
    all: Welford,
    per: [Welford; 256],
}

impl Default for GroupedAccumulator {
    fn default() -> Self {
        Self::new()
    }
}

impl GroupedAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        GroupedAccumulator {
            all: Welford::new(),
            per: [Welford::new(); 256],
        }
    }

    /// Add one sample with its segment label.
    #[inline]
    pub fn push(&mut self, value: f64, label: u8) {
        self.all.push(value);
        self.per[label as usize].push(value);
    }

    /// Statistics per label that occurred and overall; errors when empty or non-finite.
    pub fn stats(&self) -> Result<GroupedStats> {
        let all = self.all.stats()?;
        let mut by_label = Vec::new();
        for (l, w) in self.per.iter().enumerate() {
            if w.count() > 0 {
                by_label.push((l as u8, w.stats()?));
            }
        }
        Ok(GroupedStats { all, by_label })
    }
}

/// Statistics of `values` per segment label (`labels[i]` labels `values[i]`) and overall.
/// Errors on empty input, mismatched lengths or non-finite values.
pub fn grouped_stats(values: &[f64], labels: &[u8]) -> Result<GroupedStats> {
    if values.len() != labels.len() {
        return Err(Error::argument(
            "labels",
            format!("{} labels", labels.len()),
            &format!("one label per value ({} values)", values.len()),
        ));
    }
    // validates emptiness and finiteness; the overall figures use the two-pass formula
    let all = Stats::from_slice(values)?;
    let mut acc = GroupedAccumulator::new();
    for (&v, &l) in values.iter().zip(labels) {
        acc.push(v, l);
    }
    let mut g = acc.stats()?;
    g.all = all;
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn stats_by_hand() {
        // {2, 4, 4, 4, 5, 5, 7, 9}: mean 5, population std 2, rms sqrt(29)
        let v = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        let s = Stats::from_slice(&v).unwrap();
        assert_eq!(s.n, 8);
        assert!(close(s.mean, 5.0, 1e-14) && close(s.std, 2.0, 1e-14));
        assert!(close(s.rms, 29f64.sqrt(), 1e-14));
        let direct = (v.iter().map(|x| x * x).sum::<f64>() / 8.0).sqrt();
        assert!(close(s.rms, direct, 1e-13));
        assert!(close(s.rms * s.rms, s.mean * s.mean + s.std * s.std, 1e-12));
        // {-1, 1}: mean 0, std 1, rms 1; single sample: std 0
        let s = Stats::from_slice(&[-1.0, 1.0]).unwrap();
        assert!(close(s.mean, 0.0, 1e-15) && close(s.std, 1.0, 1e-15) && close(s.rms, 1.0, 1e-15));
        let s = Stats::from_slice(&[-3.0]).unwrap();
        assert_eq!((s.mean, s.std, s.rms), (-3.0, 0.0, 3.0));
        assert!(s.sample_std().is_none());
        let s8 = Stats::from_slice(&v).unwrap();
        assert!(close(
            s8.sample_std().unwrap(),
            (32.0f64 / 7.0).sqrt(),
            1e-14
        ));
        // large offset: no cancellation
        let big: Vec<f64> = v.iter().map(|x| x + 1e9).collect();
        let s = Stats::from_slice(&big).unwrap();
        assert!(close(s.std, 2.0, 1e-6), "{s:?}");
        let mut w = Welford::new();
        big.iter().for_each(|&x| w.push(x));
        assert!(close(w.stats().unwrap().std, 2.0, 1e-6));
        // Welford agrees with two-pass; merge agrees with one pass
        let mut a = Welford::new();
        let mut b = Welford::new();
        v[..3].iter().for_each(|&x| a.push(x));
        v[3..].iter().for_each(|&x| b.push(x));
        a.merge(&b);
        let s = a.stats().unwrap();
        assert!(close(s.mean, 5.0, 1e-14) && close(s.std, 2.0, 1e-14) && s.n == 8);
        // convention flips only the mean
        let p = s.in_convention(Convention::Paper);
        assert_eq!((p.mean, p.std, p.rms), (-s.mean, s.std, s.rms));
        // empty or non-finite input
        assert!(Stats::from_slice(&[]).is_err());
        assert!(Stats::from_slice(&[1.0, f64::NAN]).is_err());
        assert!(Welford::new().stats().is_err());
        let mut w = Welford::new();
        w.push(f64::INFINITY);
        assert!(w.stats().is_err());
    }

    #[test]
    fn grouped_by_label() {
        // labels: 0 line, 1 fillet, 2 orbit
        let v = [1.0, 3.0, 10.0, -2.0, 2.0, 20.0, 5.0];
        let l = [0u8, 0, 2, 1, 1, 2, 0];
        let g = grouped_stats(&v, &l).unwrap();
        assert_eq!(
            g.by_label.iter().map(|x| x.0).collect::<Vec<_>>(),
            vec![0, 1, 2]
        );
        let line = g.label(0).unwrap();
        assert_eq!(line.n, 3);
        assert!(close(line.mean, 3.0, 1e-14));
        assert!(close(line.std, (8.0f64 / 3.0).sqrt(), 1e-14));
        let fil = g.label(1).unwrap();
        assert!(close(fil.mean, 0.0, 1e-14) && close(fil.std, 2.0, 1e-14));
        let orb = g.label(2).unwrap();
        assert!(close(orb.mean, 15.0, 1e-14) && close(orb.std, 5.0, 1e-14));
        assert!(close(orb.rms, 250f64.sqrt(), 1e-12));
        assert!(g.label(3).is_none());
        assert_eq!(g.all.n, 7);
        assert!(close(g.all.mean, 39.0 / 7.0, 1e-13));
        let all = Stats::from_slice(&v).unwrap();
        assert_eq!(g.all, all);
        // streaming accumulator gives the same
        let mut acc = GroupedAccumulator::new();
        v.iter().zip(&l).for_each(|(&x, &k)| acc.push(x, k));
        let s = acc.stats().unwrap();
        assert!(close(s.all.std, all.std, 1e-13));
        assert_eq!(s.by_label.len(), 3);
        assert!(grouped_stats(&v, &l[..3]).is_err());
        assert!(grouped_stats(&[], &[]).is_err());
        assert!(GroupedAccumulator::new().stats().is_err());
    }

    #[test]
    fn paper_tables_rms_consistency() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/paper_flight_tables.csv"
        );
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (cf, cs, cc) = (col("flight"), col("segment"), col("controller"));
        let (cm, cd, cr) = (
            col("img450_mean_m"),
            col("img450_std_m"),
            col("img450_rms_m"),
        );
        // Rows whose printed RMS is NOT sqrt(mean^2 + std^2) within print rounding:
        // - flight 2 / RATC: prints 26.3 m where sqrt(6.7^2 + 22.4^2) = 23.4 m (a typo; the
        //   CSV notes it);
        // - flight 3 / gopro, both controllers: 84.3 vs 84.67 m and 39.7 vs 39.97 m, gaps
        //   beyond the worst-case rounding bound (~0.12 and ~0.11 m) although the CSV note
        //   says otherwise. Both fit a sample (n-1) standard deviation with n ~ 55..110
        //   samples, an unconfirmed guess; the library's `Stats::std` is the population one.
        let (mut rows, mut typo_seen, mut gopro_seen) = (0, false, 0);
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            let num = |i: usize| f[i].trim().parse::<f64>().unwrap();
            let (mean, std, rms) = (num(cm), num(cd), num(cr));
            let s = Stats::from_moments(1, mean, std * std).unwrap();
            let gap = (s.rms - rms).abs();
            // worst case of printing mean, std and rms to 0.1 m (each +-0.05)
            let bound = 0.05 * (mean.abs() + std) / s.rms + 0.05;
            let name = format!("{}/{}/{}", f[cf], f[cs], f[cc]);
            rows += 1;
            if f[cf] == "2" && f[cc] == "RATC" {
                assert!(gap > 2.0, "{name} expected inconsistent, gap {gap}");
                assert!(close(s.rms, 23.4, 0.05));
                typo_seen = true;
            } else if f[cs] == "gopro" {
                assert!(gap > bound && gap < 0.5, "{name}: gap {gap}, bound {bound}");
                assert!(
                    s.rms > rms,
                    "{name}: printed RMS expected below the formula"
                );
                gopro_seen += 1;
            } else {
                assert!(
                    gap <= 0.15 && gap <= bound,
                    "{name}: gap {gap}, bound {bound}"
                );
            }
        }
        assert_eq!(rows, 10);
        assert!(typo_seen);
        assert_eq!(gopro_seen, 2);
    }
}
