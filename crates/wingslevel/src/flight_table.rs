//! The paper-layout flight table: image-error, lateral-error, roll and sideslip statistics
//! of a set of samples, with ONE column schema for simulated flights and for flight logs.
//!
//! Python's `FlightResult.stats`, `compare.window_stats` (and so the sweeps) and
//! `logs.segment_stats` all call [`table_row`] through the binding; none computes a mean or a
//! standard deviation of these quantities itself.
//!
//! # Schema (in this order)
//! `n`, then per height `img{tag}_mean_m`, `img{tag}_std_m`, `img{tag}_rms_m`, then
//! `lat_mean_m`, `lat_std_m`, `lat_rms_m`, `roll_mean_deg`, `roll_std_deg`, `roll_rms_deg`,
//! `beta_mean_deg`, `beta_std_deg` ([`column_names`]). Standard deviations are population
//! (divide by `n`, 1 sigma) as in the paper's tables; RMS is `sqrt(mean^2 + std^2)`.
//!
//! # Signs
//! Inputs are in the library's convention: lateral error right-positive, roll positive
//! right wing down. The lateral and image errors are reported in the requested
//! [`Convention`] (only their means change sign); roll and sideslip are never flipped.

use crate::error::{Error, Result};
use crate::image::{Convention, image_error};
use crate::stats::Stats;

/// Height above flat ground of an image-error column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Height<'a> {
    /// The same height for every sample, m.
    Fixed(f64),
    /// One height per sample (e.g. a log's measured height above ground), m.
    PerSample(&'a [f64]),
}

impl Height<'_> {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        match self {
            Height::Fixed(h) => *h,
            Height::PerSample(h) => h[i],
        }
    }
}

/// One image-error column set: its tag (`img{tag}_*`) and height.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightColumn<'a> {
    /// Tag in the column names, e.g. `"150"` or `"log"` (see [`height_tag`]).
    pub tag: String,
    /// The height.
    pub height: Height<'a>,
}

/// What to do with a non-finite sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NonFinite {
    /// Refuse it with an error naming the series and the sample (simulated flights).
    #[default]
    Refuse,
    /// Leave it out of that quantity's statistics; a quantity without any finite sample
    /// reads NaN (logs, where e.g. the height above ground may be missing).
    Skip,
}

/// The per-sample series of one flight, library sign convention, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSeries<'a> {
    /// Lateral error from the desired track, m, positive right of the track.
    pub lateral_right_m: &'a [f64],
    /// Roll angle, rad, positive right wing down.
    pub phi_rad: &'a [f64],
    /// Sideslip, rad (absent in logs without a sideslip estimate: NaN columns).
    pub beta_rad: Option<&'a [f64]>,
}

impl ErrorSeries<'_> {
    /// Check that every series has the same length; returns it.
    pub fn check(&self, heights: &[HeightColumn<'_>]) -> Result<usize> {
        let n = self.lateral_right_m.len();
        let same = |name: &str, len: usize| {
            if len == n {
                Ok(())
            } else {
                Err(Error::argument(
                    name,
                    format!("{len} samples"),
                    &format!("one value per lateral-error sample ({n})"),
                ))
            }
        };
        same("phi", self.phi_rad.len())?;
        if let Some(b) = self.beta_rad {
            same("beta", b.len())?;
        }
        for h in heights {
            match h.height {
                Height::PerSample(v) => same(&format!("height {}", h.tag), v.len())?,
                Height::Fixed(v) => {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(Error::argument(
                            "agl_m",
                            v,
                            "a finite height above ground >= 0 (m)",
                        ));
                    }
                }
            }
        }
        Ok(n)
    }
}

/// Column tag of a fixed height, formatted as Python's `f"{h:g}"` (6 significant digits,
/// trailing zeros dropped): `150.0 -> "150"`, `12.5 -> "12.5"`, `1e-5 -> "1e-05"`.
pub fn height_tag(h: f64) -> String {
    if !h.is_finite() {
        return format!("{h}");
    }
    if h == 0.0 {
        return "0".to_string();
    }
    let sci = format!("{h:.5e}");
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let strip = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (-4..6).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        strip(format!("{h:.decimals$}"))
    } else {
        let m = strip(mantissa.to_string());
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", exp.abs())
    }
}

/// The column names of a table row, in order, for image-error tags `tags`.
pub fn column_names<S: AsRef<str>>(tags: &[S]) -> Vec<String> {
    let mut out = vec!["n".to_string()];
    for t in tags {
        let t = t.as_ref();
        for s in ["mean", "std", "rms"] {
            out.push(format!("img{t}_{s}_m"));
        }
    }
    for c in [
        "lat_mean_m",
        "lat_std_m",
        "lat_rms_m",
        "roll_mean_deg",
        "roll_std_deg",
        "roll_rms_deg",
        "beta_mean_deg",
        "beta_std_deg",
    ] {
        out.push(c.to_string());
    }
    out
}

/// Statistics of the values of `indices` (in `0..n`) given by `value(i)`.
fn stats_of(
    what: &str,
    indices: &[usize],
    nonfinite: NonFinite,
    buf: &mut Vec<f64>,
    value: impl Fn(usize) -> f64,
) -> Result<Option<Stats>> {
    buf.clear();
    for &i in indices {
        let v = value(i);
        if v.is_finite() {
            buf.push(v);
        } else if nonfinite == NonFinite::Refuse {
            return Err(Error::argument(
                &format!("{what}[{i}]"),
                v,
                "a finite sample (or nonfinite='skip')",
            ));
        }
    }
    if buf.is_empty() {
        if nonfinite == NonFinite::Refuse {
            return Err(Error::argument("group", "[]", "at least one sample"));
        }
        return Ok(None);
    }
    Stats::from_slice(buf).map(Some)
}

/// One row of the flight table over the samples `indices`, as `(column, value)` pairs in
/// the order of [`column_names`]. Lateral and image errors are in `conv`; roll and sideslip
/// in degrees. With [`NonFinite::Skip`] each quantity uses its finite samples (NaN when it
/// has none) and `n` counts the group's samples.
///
/// Errors: an index out of range, mismatched lengths, a negative or non-finite fixed
/// height, a non-finite sample or an empty group under [`NonFinite::Refuse`].
pub fn table_row(
    series: &ErrorSeries<'_>,
    heights: &[HeightColumn<'_>],
    indices: &[usize],
    conv: Convention,
    nonfinite: NonFinite,
) -> Result<Vec<(String, f64)>> {
    let n = series.check(heights)?;
    if let Some(&i) = indices.iter().find(|&&i| i >= n) {
        return Err(Error::argument(
            "group index",
            i,
            &format!("an index below the number of samples ({n})"),
        ));
    }
    let lat = series.lateral_right_m;
    let phi = series.phi_rad;
    let mut buf = Vec::with_capacity(indices.len());
    let mut out = vec![("n".to_string(), indices.len() as f64)];
    let push3 = |out: &mut Vec<(String, f64)>, prefix: &str, unit: &str, s: Option<Stats>| {
        let (m, sd, r) = s.map_or((f64::NAN, f64::NAN, f64::NAN), |s| (s.mean, s.std, s.rms));
        out.push((format!("{prefix}_mean_{unit}"), m));
        out.push((format!("{prefix}_std_{unit}"), sd));
        out.push((format!("{prefix}_rms_{unit}"), r));
    };
    for h in heights {
        let s = stats_of(
            &format!("image error {}", h.tag),
            indices,
            nonfinite,
            &mut buf,
            |i| image_error(lat[i], phi[i], h.height.at(i), conv),
        )?;
        push3(&mut out, &format!("img{}", h.tag), "m", s);
    }
    let s = stats_of("lateral_error", indices, nonfinite, &mut buf, |i| {
        conv.from_right_positive(lat[i])
    })?;
    push3(&mut out, "lat", "m", s);
    let s = stats_of("phi", indices, nonfinite, &mut buf, |i| phi[i].to_degrees())?;
    push3(&mut out, "roll", "deg", s);
    let s = match series.beta_rad {
        Some(b) => stats_of("beta", indices, nonfinite, &mut buf, |i| b[i].to_degrees())?,
        None => None,
    };
    let (m, sd) = s.map_or((f64::NAN, f64::NAN), |s| (s.mean, s.std));
    out.push(("beta_mean_deg".to_string(), m));
    out.push(("beta_std_deg".to_string(), sd));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_g_format() {
        for (h, s) in [
            (150.0, "150"),
            (450.0, "450"),
            (12.5, "12.5"),
            (0.0, "0"),
            (1e-5, "1e-05"),
            (1234567.0, "1.23457e+06"),
            (0.1, "0.1"),
            (100000.0, "100000"),
        ] {
            assert_eq!(height_tag(h), s, "{h}");
        }
    }

    #[test]
    fn steady_bank_gives_h_tan_phi() {
        // constant bank phi and lateral error e: image error e - h tan(phi) exactly, std 0
        let phi = vec![0.2; 50];
        let lat = vec![3.0; 50];
        let series = ErrorSeries {
            lateral_right_m: &lat,
            phi_rad: &phi,
            beta_rad: None,
        };
        let heights = [HeightColumn {
            tag: height_tag(150.0),
            height: Height::Fixed(150.0),
        }];
        let idx: Vec<usize> = (0..50).collect();
        let row = table_row(
            &series,
            &heights,
            &idx,
            Convention::RightPositive,
            NonFinite::Refuse,
        )
        .unwrap();
        let get = |k: &str| row.iter().find(|(c, _)| c == k).unwrap().1;
        let want = 3.0 - 150.0 * 0.2_f64.tan();
        assert!((get("img150_mean_m") - want).abs() < 1e-12);
        assert!(get("img150_std_m").abs() < 1e-12);
        assert!((get("img150_rms_m") - want.abs()).abs() < 1e-12);
        assert!(get("beta_mean_deg").is_nan());
        let names: Vec<String> = row.iter().map(|(c, _)| c.clone()).collect();
        assert_eq!(names, column_names(&["150"]));
        let paper = table_row(
            &series,
            &heights,
            &idx,
            Convention::Paper,
            NonFinite::Refuse,
        )
        .unwrap();
        let getp = |k: &str| paper.iter().find(|(c, _)| c == k).unwrap().1;
        assert_eq!(getp("img150_mean_m"), -get("img150_mean_m"));
        assert_eq!(getp("lat_mean_m"), -3.0);
        assert_eq!(getp("roll_mean_deg"), get("roll_mean_deg"));
    }

    #[test]
    fn skip_and_refuse_non_finite() {
        let lat = [1.0, f64::NAN, 3.0];
        let phi = [0.0; 3];
        let s = ErrorSeries {
            lateral_right_m: &lat,
            phi_rad: &phi,
            beta_rad: None,
        };
        let idx = [0, 1, 2];
        assert!(table_row(&s, &[], &idx, Convention::RightPositive, NonFinite::Refuse).is_err());
        let row = table_row(&s, &[], &idx, Convention::RightPositive, NonFinite::Skip).unwrap();
        assert_eq!(row[0].1, 3.0); // n counts the group
        assert_eq!(row[1], ("lat_mean_m".to_string(), 2.0));
        assert_eq!(row[2], ("lat_std_m".to_string(), 1.0));
        assert!(table_row(&s, &[], &[3], Convention::RightPositive, NonFinite::Skip).is_err());
    }
}
