//! The seabed: a surface z = h(x, y), flat, a sloped plane, or bathymetry on a regular grid.
//!
//! A seabed is a surface, not a solid: a point found below it, however deep, is in contact
//! and is pushed up along the surface normal, never through.

use nalgebra::Vector3;

use crate::contact::Touch;

/// The seabed's height field, world frame (z up, origin at the mean free surface); `Flat` and
/// `Plane` are also the scene file's `seabed` forms of those names (serde, behind the `serde`
/// feature).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub enum Seabed {
    /// Flat at z = -depth.
    Flat {
        /// Water depth \[m\], > 0.
        depth: f64,
    },
    /// A plane z = -depth + slope_x x + slope_y y.
    Plane {
        /// Water depth at the origin (x = y = 0) \[m\].
        depth: f64,
        /// dz/dx of the seabed (dimensionless; tan of the slope along x).
        slope_x: f64,
        /// dz/dy of the seabed (dimensionless).
        slope_y: f64,
    },
    /// Bathymetry on a regular x-y grid, bilinear in each cell. No text form of its own: a
    /// scene builds it from a grid of depths or a MoorDyn file ([`Bathymetry::new`],
    /// [`Bathymetry::read_moordyn`]).
    #[cfg_attr(feature = "serde", serde(skip))]
    Grid(Bathymetry),
}

impl Seabed {
    /// The seabed's height z = h(x, y) \[m\] and its gradient (dh/dx, dh/dy) at (x, y) \[m\].
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> (f64, f64, f64) {
        match self {
            Seabed::Flat { depth } => (-depth, 0.0, 0.0),
            Seabed::Plane {
                depth,
                slope_x,
                slope_y,
            } => (-depth + slope_x * x + slope_y * y, *slope_x, *slope_y),
            Seabed::Grid(b) => b.height(x, y),
        }
    }

    /// The contact of a sphere of radius `radius` \[m\] centred at `p_w` \[m\] (world frame)
    /// with the seabed, or `None` when it is clear of it. The normal is the surface's upward
    /// unit normal at (x, y); the penetration is the surface's height above the sphere's
    /// lowest point measured along that normal, (h - z) n_z + radius (exact for a plane).
    #[inline]
    pub fn touch(&self, p_w: &Vector3<f64>, radius: f64) -> Option<Touch> {
        let (h, gx, gy) = self.height(p_w.x, p_w.y);
        let inv = 1.0 / (1.0 + gx * gx + gy * gy).sqrt();
        let depth = (h - p_w.z) * inv + radius;
        (depth > 0.0).then(|| Touch {
            normal: Vector3::new(-gx * inv, -gy * inv, inv),
            depth,
        })
    }

    /// The highest point of the seabed z \[m\] (for bounding boxes of queries).
    pub fn top(&self) -> f64 {
        match self {
            Seabed::Flat { depth } => -depth,
            Seabed::Plane { .. } => f64::INFINITY,
            Seabed::Grid(b) => b.z.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// Bathymetry on a regular grid: strictly increasing x and y ticks and the seabed's z at
/// every node. Bilinear in each cell; outside the grid, the height at the nearest point of the
/// grid's edge (the nearest edge's height, flat across the edge, as MoorDyn does).
#[derive(Debug, Clone, PartialEq)]
pub struct Bathymetry {
    /// x ticks \[m\], world frame, strictly increasing, at least 2.
    xs: Vec<f64>,
    /// y ticks \[m\], world frame, strictly increasing, at least 2.
    ys: Vec<f64>,
    /// z \[m\] (world frame, up; the seabed is below the surface: negative) at node (i, j),
    /// row-major: index j * nx + i.
    z: Vec<f64>,
}

/// Bad bathymetry: where (a 1-based line for a file, 0 otherwise) and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct BathymetryError {
    /// 1-based line in the file, or 0 when the grid did not come from a file.
    pub line: usize,
    /// What is wrong, with the value and what was expected.
    pub message: String,
}

impl std::fmt::Display for BathymetryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: {}", self.line, self.message)
        } else {
            f.write_str(&self.message)
        }
    }
}

impl std::error::Error for BathymetryError {}

/// Why a MoorDyn bathymetry file was refused: its name, and what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum MoorDynFileError {
    /// The file cannot be read.
    Unreadable {
        /// The file, as given.
        file: String,
        /// The system's reason.
        reason: String,
    },
    /// Larger than [`MAX_FILE_BYTES`]: refused before it is read.
    TooLarge {
        /// The file, as given.
        file: String,
        /// Its size \[bytes\].
        size: u64,
    },
    /// Its text is not a bathymetry ([`Bathymetry::from_moordyn`]).
    Content {
        /// The file, as given.
        file: String,
        /// The line and what was expected.
        error: BathymetryError,
    },
}

// Written by hand: a content error names the line only when it has one (`FILE:LINE: ...`).
impl std::fmt::Display for MoorDynFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unreadable { file, reason } => write!(f, "{file}: cannot be read ({reason})"),
            Self::TooLarge { file, size } => write!(
                f,
                "{file}: {size} bytes: at most {MAX_FILE_BYTES} are read (refused before reading)"
            ),
            Self::Content { file, error } => match error.line {
                0 => write!(f, "{file}: {}", error.message),
                k => write!(f, "{file}:{k}: {}", error.message),
            },
        }
    }
}

impl std::error::Error for MoorDynFileError {}

fn err(line: usize, message: String) -> BathymetryError {
    BathymetryError { line, message }
}

/// The most grid nodes a bathymetry may have (16 Mi nodes, 128 MiB of heights).
pub const MAX_GRID_NODES: usize = 1 << 24;

/// The largest bathymetry file read (1 GiB).
pub const MAX_FILE_BYTES: u64 = 1 << 30;

impl Bathymetry {
    /// A grid from its ticks \[m\] and z \[m\] per node, `z[j][i]` at (xs\[i\], ys\[j\]).
    /// Errors name the row or tick and the expectation.
    pub fn new(xs: Vec<f64>, ys: Vec<f64>, z: Vec<Vec<f64>>) -> Result<Self, BathymetryError> {
        check_ticks("x", &xs, 0)?;
        check_ticks("y", &ys, 0)?;
        if z.len() != ys.len() {
            return Err(err(
                0,
                format!(
                    "z has {} rows: expected one per y tick ({})",
                    z.len(),
                    ys.len()
                ),
            ));
        }
        let mut flat = Vec::with_capacity(xs.len() * ys.len());
        for (j, row) in z.iter().enumerate() {
            if row.len() != xs.len() {
                return Err(err(
                    0,
                    format!(
                        "z row {j} has {} values: expected one per x tick ({})",
                        row.len(),
                        xs.len()
                    ),
                ));
            }
            if let Some(i) = row.iter().position(|v| !v.is_finite()) {
                return Err(err(
                    0,
                    format!("z[{j}][{i}] = {}: expected a finite height", row[i]),
                ));
            }
            flat.extend_from_slice(row);
        }
        Ok(Self { xs, ys, z: flat })
    }

    /// Reads MoorDyn's (MoorDyn-C) bathymetry file: a line `nx ny`, a line of nx x ticks, a
    /// line of ny y ticks, then `x y depth` rows (depth positive down, so z = -depth), one per
    /// grid node, in any order, each x and y one of the ticks. Every node must be given once.
    /// Errors name the 1-based line.
    pub fn from_moordyn(text: &str) -> Result<Self, BathymetryError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let numbers = |(k, l): (usize, &str)| -> Result<(usize, Vec<f64>), BathymetryError> {
            l.split_whitespace()
                .map(|w| {
                    w.parse::<f64>()
                        .map_err(|_| err(k, format!("`{w}`: expected a number")))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(|v| (k, v))
        };
        let mut next = |what: &str| {
            lines
                .next()
                .ok_or_else(|| err(0, format!("the file ends before {what}")))
                .and_then(numbers)
        };
        let (k, head) = next("the line `nx ny`")?;
        let (nx, ny) = match head[..] {
            [a, b] if a >= 2.0 && b >= 2.0 && a.fract() == 0.0 && b.fract() == 0.0 => {
                (a as usize, b as usize)
            }
            _ => {
                return Err(err(
                    k,
                    format!("{head:?}: expected `nx ny`, two whole numbers >= 2"),
                ))
            }
        };
        if nx.saturating_mul(ny) > MAX_GRID_NODES {
            return Err(err(
                k,
                format!(
                    "{nx} x {ny} nodes: at most {MAX_GRID_NODES} are allowed (refused before reading)"
                ),
            ));
        }
        let (kx, xs) = next("the x ticks")?;
        if xs.len() != nx {
            return Err(err(kx, format!("{} x ticks: expected nx = {nx}", xs.len())));
        }
        check_ticks("x", &xs, kx)?;
        let (ky, ys) = next("the y ticks")?;
        if ys.len() != ny {
            return Err(err(ky, format!("{} y ticks: expected ny = {ny}", ys.len())));
        }
        check_ticks("y", &ys, ky)?;
        let mut z = vec![f64::NAN; nx * ny];
        let mut seen = 0;
        for entry in lines {
            let (k, row) = numbers(entry)?;
            let [x, y, depth] = row[..] else {
                return Err(err(k, format!("{row:?}: expected `x y depth`")));
            };
            let tick = |ts: &[f64], v: f64, name: &str| {
                ts.iter().position(|&t| t == v).ok_or_else(|| {
                    err(
                        k,
                        format!("{name} = {v}: expected one of the {name} ticks {ts:?}"),
                    )
                })
            };
            let (i, j) = (tick(&xs, x, "x")?, tick(&ys, y, "y")?);
            if !depth.is_finite() {
                return Err(err(k, format!("depth {depth}: expected a finite number")));
            }
            if !z[j * nx + i].is_nan() {
                return Err(err(k, format!("node ({x}, {y}) is given twice")));
            }
            z[j * nx + i] = -depth;
            seen += 1;
        }
        if seen != nx * ny {
            let missing = z.iter().position(|v| v.is_nan()).unwrap_or(0);
            return Err(err(
                0,
                format!(
                    "{seen} of {} grid nodes given; node (x = {}, y = {}) is missing",
                    nx * ny,
                    xs[missing % nx],
                    ys[missing / nx]
                ),
            ));
        }
        Ok(Self { xs, ys, z })
    }

    /// Reads a MoorDyn bathymetry file ([`Bathymetry::from_moordyn`]); errors name the file
    /// and line (`FILE:LINE: ...`). The file's size is checked before it is read.
    pub fn read_moordyn(path: &std::path::Path) -> Result<Self, MoorDynFileError> {
        let file = || path.display().to_string();
        let unreadable = |e: std::io::Error| MoorDynFileError::Unreadable {
            file: file(),
            reason: e.to_string(),
        };
        let size = std::fs::metadata(path).map_err(unreadable)?.len();
        if size > MAX_FILE_BYTES {
            return Err(MoorDynFileError::TooLarge { file: file(), size });
        }
        let text = std::fs::read_to_string(path).map_err(unreadable)?;
        Self::from_moordyn(&text).map_err(|error| MoorDynFileError::Content {
            file: file(),
            error,
        })
    }

    /// Height z \[m\] and gradient (dz/dx, dz/dy) at (x, y), bilinear in the cell; outside the
    /// grid, at the nearest edge point (and no slope across the edge).
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (i, sx, inside_x) = cell(&self.xs, x);
        let (j, sy, inside_y) = cell(&self.ys, y);
        let nx = self.xs.len();
        let z00 = self.z[j * nx + i];
        let z10 = self.z[j * nx + i + 1];
        let z01 = self.z[(j + 1) * nx + i];
        let z11 = self.z[(j + 1) * nx + i + 1];
        let (hx, hy) = (self.xs[i + 1] - self.xs[i], self.ys[j + 1] - self.ys[j]);
        let a = z00 + (z10 - z00) * sx;
        let b = z01 + (z11 - z01) * sx;
        let h = a + (b - a) * sy;
        let gx = if inside_x {
            ((z10 - z00) + ((z11 - z01) - (z10 - z00)) * sy) / hx
        } else {
            0.0
        };
        let gy = if inside_y { (b - a) / hy } else { 0.0 };
        (h, gx, gy)
    }

    /// The x ticks \[m\].
    pub fn xs(&self) -> &[f64] {
        &self.xs
    }

    /// The y ticks \[m\].
    pub fn ys(&self) -> &[f64] {
        &self.ys
    }
}

/// The cell holding `v` and the fraction across it, clamped to the grid, and whether `v` was
/// inside the ticks' span.
#[inline]
fn cell(ticks: &[f64], v: f64) -> (usize, f64, bool) {
    let n = ticks.len();
    if v <= ticks[0] {
        return (0, 0.0, false);
    }
    if v >= ticks[n - 1] {
        return (n - 2, 1.0, false);
    }
    let i = ticks.partition_point(|&t| t <= v) - 1;
    let i = i.min(n - 2);
    (i, (v - ticks[i]) / (ticks[i + 1] - ticks[i]), true)
}

fn check_ticks(name: &str, ts: &[f64], line: usize) -> Result<(), BathymetryError> {
    if ts.len() < 2 {
        return Err(err(
            line,
            format!("{} {name} ticks: expected at least 2", ts.len()),
        ));
    }
    if let Some(k) = ts.iter().position(|t| !t.is_finite()) {
        return Err(err(
            line,
            format!("{name} tick {k} = {}: expected a finite number", ts[k]),
        ));
    }
    if let Some(k) = ts.windows(2).position(|w| w[1] <= w[0]) {
        return Err(err(
            line,
            format!(
                "{name} ticks {} then {}: expected strictly increasing ticks",
                ts[k],
                ts[k + 1]
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Bathymetry {
        // z = -100 + 0.1 x + 0.05 y at the nodes: bilinear reproduces the plane exactly
        let xs = vec![0.0, 10.0, 30.0];
        let ys = vec![-5.0, 5.0];
        let z = ys
            .iter()
            .map(|y| xs.iter().map(|x| -100.0 + 0.1 * x + 0.05 * y).collect())
            .collect();
        Bathymetry::new(xs, ys, z).unwrap()
    }

    #[test]
    fn bilinear_grid_reproduces_a_plane_and_its_gradient() {
        let b = grid();
        let (h, gx, gy) = b.height(17.0, 1.0);
        assert!((h - (-100.0 + 1.7 + 0.05)).abs() < 1e-12);
        assert!((gx - 0.1).abs() < 1e-12 && (gy - 0.05).abs() < 1e-12);
    }

    #[test]
    fn outside_the_grid_the_nearest_edge_holds_flat_across_it() {
        let b = grid();
        let (h, gx, gy) = b.height(50.0, 1.0);
        assert!((h - (-100.0 + 3.0 + 0.05)).abs() < 1e-12);
        assert_eq!(gx, 0.0);
        assert!((gy - 0.05).abs() < 1e-12);
        let (h, _, gy) = b.height(-3.0, -40.0);
        assert!((h - (-100.0 - 0.25)).abs() < 1e-12);
        assert_eq!(gy, 0.0);
    }

    #[test]
    fn moordyn_file_reads_depths_positive_down_in_any_order() {
        let text = "2 2\n0 10\n0 20\n10 20 90\n0 0 100\n10 0 100\n0 20 90\n";
        let b = Bathymetry::from_moordyn(text).unwrap();
        assert_eq!(b.height(5.0, 10.0).0, -95.0);
        assert_eq!(b.height(0.0, 20.0).0, -90.0);
    }

    #[test]
    fn moordyn_file_with_a_missing_node_or_an_off_grid_row_is_refused_with_its_line() {
        let missing = "2 2\n0 10\n0 20\n0 0 100\n10 0 100\n0 20 90\n";
        let e = Bathymetry::from_moordyn(missing).unwrap_err();
        assert!(e.message.contains("3 of 4") && e.message.contains("x = 10, y = 20"));
        let off = "2 2\n0 10\n0 20\n0 0 100\n5 0 100\n";
        let e = Bathymetry::from_moordyn(off).unwrap_err();
        assert_eq!(e.line, 5);
        let shape = "2 3\n0 10\n0 20\n";
        assert_eq!(Bathymetry::from_moordyn(shape).unwrap_err().line, 3);
    }

    #[test]
    fn a_point_below_the_seabed_is_pushed_up_along_the_normal_however_deep() {
        let s = Seabed::Plane {
            depth: 100.0,
            slope_x: 0.5,
            slope_y: 0.0,
        };
        let t = s.touch(&Vector3::new(0.0, 0.0, -150.0), 0.1).unwrap();
        assert!(t.normal.z > 0.0 && t.normal.x < 0.0);
        // distance to the plane z = -100 + 0.5 x from (0, -150): 50 / sqrt(1.25)
        assert!((t.depth - (50.0 / 1.25f64.sqrt() + 0.1)).abs() < 1e-12);
        assert!(s.touch(&Vector3::new(0.0, 0.0, -99.0), 0.1).is_none());
    }
}
