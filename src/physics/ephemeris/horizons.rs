//! Reader of JPL Horizons VECTORS exports (the paper's source of the Moon's position,
//! Section IV.A.1).
//!
//! Horizons writes a header, then the table between the lines `$$SOE` and `$$EOE`. Both of
//! its layouts are read:
//!
//! ```text
//! 2461125.500000000 = A.D. 2026-Mar-26 00:00:00.0000 TDB          (text, VEC_TABLE 2 or 3)
//!  X =-4.855208863341871E+04 Y = 3.252520634759115E+05 Z = 1.732695573967912E+05
//!  VX=-1.047058145266017E+00 VY=-8.054353378397186E-02 VZ=-8.339028628522661E-02
//!
//! 2461125.500000000, A.D. 2026-Mar-26 00:00:00.0000, -4.85E+04, 3.25E+05, ...   (CSV_FORMAT=YES)
//! ```
//!
//! What the header says is honoured: `Output units` (KM-S, KM-D, AU-D), a `Reference plane`
//! of the ecliptic (rotated to the equator by ε = 84381.448″, Horizons' obliquity of J2000),
//! the time scale (`JDTDB` or `JDUT`, or a trailing `TDB`/`UT` on text records; UT is taken
//! as UTC and moved to TDB by `hifitime`, leap seconds and all), and the centre, which must be the Earth (`Center
//! body name: Earth (399)` or a geocentric site). A table without velocities (VEC_TABLE 1)
//! gets velocities estimated from the positions. Lines other than records (blank, `LT=`
//! lines of VEC_TABLE 3 and extra columns) are ignored.

use std::path::Path;

use nalgebra::Vector3;

use super::interp::{HermiteTable, TableError};
use crate::physics::time::{r1, tdb_seconds_of_jd_utc, ARCSEC, J2000_JD, SECONDS_PER_DAY};

const AU_KM: f64 = 149_597_870.700;
/// Horizons' obliquity of the J2000 ecliptic, rad.
const HORIZONS_OBLIQUITY: f64 = 84_381.448 * ARCSEC;

/// Why a Horizons file could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HorizonsError {
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("line {line}: {message}")]
    Format { line: usize, message: String },
    #[error("{0}")]
    Table(#[from] TableError),
}

/// Reads a Horizons vector table file into an interpolation table.
pub fn read_horizons(path: &Path) -> Result<HermiteTable, HorizonsError> {
    let text = std::fs::read_to_string(path).map_err(|e| HorizonsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_horizons(&text, &path.display().to_string())
}

#[derive(Clone, Copy, PartialEq)]
enum Scale {
    Tdb,
    Ut,
}

struct Record {
    jd: f64,
    scale: Scale,
    pos: [Option<f64>; 3],
    vel: [Option<f64>; 3],
    line: usize,
}

/// Parses the text of a Horizons vector table; `name` names it in the table's description.
pub fn parse_horizons(text: &str, name: &str) -> Result<HermiteTable, HorizonsError> {
    let lines: Vec<&str> = text.lines().collect();
    let fmt = |line: usize, message: String| HorizonsError::Format { line, message };
    let soe = lines
        .iter()
        .position(|l| l.trim() == "$$SOE")
        .ok_or_else(|| fmt(lines.len(), "no `$$SOE` line: not a Horizons table".into()))?;
    let eoe = lines[soe + 1..]
        .iter()
        .position(|l| l.trim() == "$$EOE")
        .map(|k| soe + 1 + k)
        .ok_or_else(|| fmt(lines.len(), "`$$SOE` without a closing `$$EOE`".into()))?;

    let Header {
        km_per_unit,
        seconds_per_time_unit,
        ecliptic,
        scale: header_scale,
        columns,
    } = header(&lines[..soe])?;
    let body = &lines[soe + 1..eoe];
    let records = if body.iter().any(|l| l.contains(',')) {
        csv_records(body, soe, columns, header_scale)?
    } else {
        text_records(body, soe, header_scale)?
    };
    if records.len() < 2 {
        return Err(fmt(
            eoe + 1,
            format!(
                "{} records between $$SOE and $$EOE; at least 2 are needed",
                records.len()
            ),
        ));
    }

    // `nan` and `inf` parse as numbers: refuse them here, before any arithmetic or time-scale
    // conversion sees them.
    for r in &records {
        let values = std::iter::once(r.jd).chain(r.pos.iter().chain(&r.vel).flatten().copied());
        if values.clone().any(|v| !v.is_finite()) {
            return Err(fmt(
                r.line,
                "a record holds a value that is not a finite number".into(),
            ));
        }
    }
    let has_vel = records.iter().all(|r| r.vel.iter().all(Option::is_some));
    let rot = if ecliptic {
        // Ecliptic of J2000 → equator: rotate the frame by −ε about x.
        r1(-HORIZONS_OBLIQUITY)
    } else {
        nalgebra::Matrix3::identity()
    };
    let mut times = Vec::with_capacity(records.len());
    let mut pos = Vec::with_capacity(records.len());
    let mut vel = Vec::with_capacity(records.len());
    for r in &records {
        let p = match r.pos {
            [Some(x), Some(y), Some(z)] => Vector3::new(x, y, z),
            _ => return Err(fmt(r.line, "record without all of X, Y and Z".to_string())),
        };
        times.push(match r.scale {
            Scale::Tdb => (r.jd - J2000_JD) * SECONDS_PER_DAY,
            Scale::Ut => tdb_seconds_of_jd_utc(r.jd),
        });
        pos.push(rot * p * (km_per_unit * 1e3));
        if has_vel {
            let v = Vector3::new(r.vel[0].unwrap(), r.vel[1].unwrap(), r.vel[2].unwrap());
            vel.push(rot * v * (km_per_unit * 1e3 / seconds_per_time_unit));
        }
    }
    Ok(HermiteTable::new(
        times,
        pos,
        has_vel.then_some(vel),
        format!("Horizons table {name} ({} records)", records.len()),
    )?)
}

/// What the header above `$$SOE` says: units, plane, the time scale of the epochs and, for
/// a CSV table, its columns.
struct Header {
    km_per_unit: f64,
    seconds_per_time_unit: f64,
    ecliptic: bool,
    scale: Option<Scale>,
    columns: Option<Vec<String>>,
}

fn header(lines: &[&str]) -> Result<Header, HorizonsError> {
    let fmt = |line: usize, message: String| HorizonsError::Format { line, message };
    let mut km_per_unit = 1.0;
    let mut seconds_per_time_unit = 1.0;
    let mut ecliptic = false;
    let mut header_scale: Option<Scale> = None;
    let mut columns: Option<Vec<String>> = None;
    for (i, raw) in lines.iter().enumerate() {
        let l = raw.trim();
        let value = |key: &str| {
            l.strip_prefix(key)
                .and_then(|r| r.trim_start().strip_prefix(':'))
                .map(str::trim)
        };
        if let Some(u) = value("Output units") {
            let u = u.to_ascii_uppercase();
            (km_per_unit, seconds_per_time_unit) = if u.starts_with("KM-S") {
                (1.0, 1.0)
            } else if u.starts_with("KM-D") {
                (1.0, SECONDS_PER_DAY)
            } else if u.starts_with("AU-D") {
                (AU_KM, SECONDS_PER_DAY)
            } else {
                return Err(fmt(
                    i + 1,
                    format!("output units {u:?}: expected KM-S, KM-D or AU-D"),
                ));
            };
        } else if let Some(p) = value("Reference plane") {
            ecliptic = p.to_ascii_lowercase().contains("ecliptic");
        } else if let Some(c) = value("Center body name") {
            if !(c.starts_with("Earth") || c.contains("(399)")) {
                return Err(fmt(
                    i + 1,
                    format!("centre body {c:?}: the table must be geocentric (Earth, 399)"),
                ));
            }
        } else if let Some(c) = value("Center-site name") {
            let c = c.to_ascii_uppercase();
            if !(c.contains("GEOCENTRIC") || c.contains("BODY CENTER")) {
                return Err(fmt(
                    i + 1,
                    format!("centre site {c:?}: the table must be Earth-centred"),
                ));
            }
        } else if l.starts_with("JDTDB") || l.starts_with("JDUT") {
            header_scale = Some(if l.starts_with("JDTDB") {
                Scale::Tdb
            } else {
                Scale::Ut
            });
            if l.contains(',') {
                columns = Some(
                    l.split(',')
                        .map(|c| c.trim().to_ascii_uppercase())
                        .filter(|c| !c.is_empty())
                        .collect(),
                );
            }
        }
    }

    Ok(Header {
        km_per_unit,
        seconds_per_time_unit,
        ecliptic,
        scale: header_scale,
        columns,
    })
}

/// The records of a CSV table (`CSV_FORMAT = YES`), body lines after `$$SOE` at line `soe`.
fn csv_records(
    body: &[&str],
    soe: usize,
    columns: Option<Vec<String>>,
    header_scale: Option<Scale>,
) -> Result<Vec<Record>, HorizonsError> {
    let fmt = |line: usize, message: String| HorizonsError::Format { line, message };
    let mut records: Vec<Record> = Vec::new();
    let cols = columns.unwrap_or_else(|| {
        ["JDTDB", "CALENDAR DATE", "X", "Y", "Z", "VX", "VY", "VZ"]
            .map(String::from)
            .to_vec()
    });
    let find = |n: &str| cols.iter().position(|c| c == n);
    let jd_col = cols.iter().position(|c| c.starts_with("JD")).unwrap_or(0);
    let pos_cols = [find("X"), find("Y"), find("Z")];
    let vel_cols = [find("VX"), find("VY"), find("VZ")];
    if pos_cols.iter().any(Option::is_none) {
        return Err(fmt(soe, "the CSV header names no X, Y, Z columns".into()));
    }
    for (k, raw) in body.iter().enumerate() {
        let line = soe + 2 + k;
        if raw.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = raw.split(',').map(str::trim).collect();
        let num = |c: usize, what: &str| -> Result<f64, HorizonsError> {
            let f = fields
                .get(c)
                .ok_or_else(|| fmt(line, format!("missing {what} field")))?;
            f.parse::<f64>()
                .map_err(|_| fmt(line, format!("{what} {f:?} is not a number")))
        };
        let mut rec = Record {
            jd: num(jd_col, "Julian day")?,
            scale: header_scale.unwrap_or(Scale::Tdb),
            pos: [None; 3],
            vel: [None; 3],
            line,
        };
        for a in 0..3 {
            rec.pos[a] = Some(num(pos_cols[a].unwrap(), ["X", "Y", "Z"][a])?);
            if let Some(c) = vel_cols[a] {
                rec.vel[a] = Some(num(c, ["VX", "VY", "VZ"][a])?);
            }
        }
        records.push(rec);
    }
    Ok(records)
}

/// The records of a text table: an epoch line, then `KEY = value` lines.
fn text_records(
    body: &[&str],
    soe: usize,
    header_scale: Option<Scale>,
) -> Result<Vec<Record>, HorizonsError> {
    let fmt = |line: usize, message: String| HorizonsError::Format { line, message };
    let mut records: Vec<Record> = Vec::new();
    for (k, raw) in body.iter().enumerate() {
        let line = soe + 2 + k;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        if l.starts_with(|c: char| c.is_ascii_digit()) {
            let first = l.split_whitespace().next().unwrap_or("");
            let jd: f64 = first
                .parse()
                .map_err(|_| fmt(line, format!("Julian day {first:?} is not a number")))?;
            let scale = if l.ends_with("UT") || l.contains(" UT ") || l.ends_with("UTC") {
                Scale::Ut
            } else if l.contains("TDB") {
                Scale::Tdb
            } else {
                header_scale.unwrap_or(Scale::Tdb)
            };
            records.push(Record {
                jd,
                scale,
                pos: [None; 3],
                vel: [None; 3],
                line,
            });
            continue;
        }
        let rec = records
            .last_mut()
            .ok_or_else(|| fmt(line, "values before the first epoch line".into()))?;
        for (key, value) in key_values(l) {
            let slot = match key {
                "X" => &mut rec.pos[0],
                "Y" => &mut rec.pos[1],
                "Z" => &mut rec.pos[2],
                "VX" => &mut rec.vel[0],
                "VY" => &mut rec.vel[1],
                "VZ" => &mut rec.vel[2],
                _ => continue,
            };
            *slot = Some(
                value
                    .parse()
                    .map_err(|_| fmt(line, format!("{key} = {value:?} is not a number")))?,
            );
        }
    }
    Ok(records)
}

/// `KEY = value` pairs of a Horizons text line (`X =-4.8E+04 Y = 3.2E+05 Z = 1.7E+05`).
fn key_values(line: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].trim();
        let key = key.rsplit(char::is_whitespace).next().unwrap_or(key);
        let after = rest[eq + 1..].trim_start();
        let end = after.find(char::is_whitespace).unwrap_or(after.len());
        out.push((key, &after[..end]));
        rest = &after[end..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "\
Center body name: Earth (399)
Output units    : KM-S
$$SOE
2461125.500000000 = A.D. 2026-Mar-26 00:00:00.0000 TDB
 X =-4.855208863341871E+04 Y = 3.252520634759115E+05 Z = 1.732695573967912E+05
 VX=-1.047058145266017E+00 VY=-8.054353378397186E-02 VZ=-8.339028628522661E-02
2461125.750000000 = A.D. 2026-Mar-26 06:00:00.0000 TDB
 X =-7.106609317563989E+04 Y = 3.229153290699623E+05 Z = 1.711508348126144E+05
 VX=-1.036950657584205E+00 VY=-1.357107611914678E-01 VZ=-1.127043276489062E-01
$$EOE
";

    #[test]
    fn text_and_csv_layouts_give_the_same_table() {
        let a = parse_horizons(TEXT, "text").unwrap();
        let csv = "\
Output units    : KM-D
            JDTDB,            Calendar Date (TDB),                      X,                      Y,                      Z,                     VX,                     VY,                     VZ,
$$SOE
2461125.500000000, A.D. 2026-Mar-26 00:00:00.0000, -4.855208863341871E+04,  3.252520634759115E+05,  1.732695573967912E+05, -9.046582375098387E+04, -6.958961318935168E+03, -7.204920735043579E+03,
2461125.750000000, A.D. 2026-Mar-26 06:00:00.0000, -7.106609317563989E+04,  3.229153290699623E+05,  1.711508348126144E+05, -8.959253681527531E+04, -1.172540976694282E+04, -9.737653908865495E+03,
$$EOE
";
        let b = parse_horizons(csv, "csv").unwrap();
        for t in [0.0, 3600.0, 21_600.0] {
            let t = (2_461_125.5 - J2000_JD) * SECONDS_PER_DAY + t;
            let (sa, sb) = (a.eval(t), b.eval(t));
            assert!((sa.position_m - sb.position_m).norm() < 1e-3);
            assert!((sa.velocity_m_s - sb.velocity_m_s).norm() < 1e-6);
        }
        let (t0, p0, v0) = a.node(0);
        assert_eq!(t0, (2_461_125.5 - J2000_JD) * SECONDS_PER_DAY);
        assert_eq!(p0.x, -4.855208863341871e7);
        assert_eq!(v0.z, -8.339028628522661e1);
    }

    #[test]
    fn ecliptic_tables_are_rotated_to_the_equator() {
        let ecl = TEXT.replace(
            "Output units    : KM-S",
            "Output units    : KM-S\nReference plane : Ecliptic of J2000.0",
        );
        let (a, b) = (
            parse_horizons(TEXT, "eq").unwrap(),
            parse_horizons(&ecl, "ecl").unwrap(),
        );
        let (_, pe, _) = a.node(0);
        let (_, pq, _) = b.node(0);
        // y_eq = y cos ε − z sin ε, z_eq = y sin ε + z cos ε with ε = 84381.448″ = 23.43929111°.
        let (s, c) = (84_381.448f64 / 3600.0).to_radians().sin_cos();
        assert!((pq.x - pe.x).abs() < 1e-6);
        assert!((pq.y - (pe.y * c - pe.z * s)).abs() < 1e-2);
        assert!((pq.z - (pe.y * s + pe.z * c)).abs() < 1e-2);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_horizons("no table here\n", "x").unwrap_err();
        assert!(e.to_string().contains("$$SOE"), "{e}");
        let bad = TEXT.replace("Y = 3.229153290699623E+05", "Y = 3.22x");
        let e = parse_horizons(&bad, "x").unwrap_err();
        assert!(e.to_string().starts_with("line 8:"), "{e}");
        // Values that parse but are not finite (hifitime would refuse a NaN Julian day).
        for (from, to) in [
            (
                "2461125.750000000 = A.D. 2026-Mar-26 06:00:00.0000 TDB",
                "2461125.75e999 UT",
            ),
            ("Z = 1.711508348126144E+05", "Z = nan"),
        ] {
            let e = parse_horizons(&TEXT.replace(from, to), "x").unwrap_err();
            assert!(e.to_string().contains("not a finite number"), "{e}");
        }
        let moon_centred = TEXT.replace("Earth (399)", "Moon (301)");
        assert!(parse_horizons(&moon_centred, "x").is_err());
    }
}
