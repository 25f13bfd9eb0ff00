//! Initial shapes.

use nalgebra::Vector3;

use crate::layout::Layout;
use crate::winch::WinchEnd;

/// Why a polyline cannot carry a tether's elements.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// Fewer than two vertices.
    #[error("a polyline needs at least two vertices")]
    TooFewVertices {
        /// The vertices given.
        count: usize,
    },
    /// Shorter than the elements need.
    #[error("the polyline is {length:.6} m long, shorter than the {need:.6} m the elements need")]
    TooShort {
        /// The polyline's length \[m\].
        length: f64,
        /// What the elements need \[m\].
        need: f64,
    },
    /// Every vertex at one place.
    #[error("the polyline's vertices coincide: no direction to lay it in")]
    NoDirection,
}

/// Initial positions \[m\] of a tether's `n` elements at `spacing` along the polyline
/// `vertices` (world frame, from the `from` mount), numbered from the `from` end, with `coiled`
/// \[m\] of it on a drum at `drum` (if any). The coiled elements lie behind the drum (see
/// [`lay_along_polyline_behind`]); for a drum at the `to` end the tether is laid from there,
/// over the polyline's first `released` \[m\] (its length less `coiled`), and the list put in the
/// scene's order by the one mapping the tether itself runs on.
pub fn lay_tether(
    vertices: &[Vector3<f64>],
    spacing: f64,
    n: usize,
    released: f64,
    coiled: f64,
    drum: Option<WinchEnd>,
) -> Result<Vec<Vector3<f64>>, ShapeError> {
    let layout = Layout::from_drum(drum, n);
    let reversed;
    let line = if layout.flipped() {
        let end = point_along_polyline(vertices, released);
        reversed = truncated_reversed(vertices, released, end);
        &reversed[..]
    } else {
        vertices
    };
    let mut positions = lay_along_polyline_behind(line, spacing, n, coiled)?;
    layout.reorder(&mut positions);
    Ok(positions)
}

/// The point at arc length `s` \[m\] along `vertices` (the last vertex beyond its end).
fn point_along_polyline(vertices: &[Vector3<f64>], s: f64) -> Vector3<f64> {
    let mut left = s;
    for w in vertices.windows(2) {
        let d = (w[1] - w[0]).norm();
        if left <= d && d > 0.0 {
            return w[0] + (w[1] - w[0]) * (left / d);
        }
        left -= d;
    }
    vertices.last().copied().unwrap_or_else(Vector3::zeros)
}

/// The polyline's first `s` \[m\], ending at `end`, from its end back to its start.
fn truncated_reversed(vertices: &[Vector3<f64>], s: f64, end: Vector3<f64>) -> Vec<Vector3<f64>> {
    let mut out = vec![vertices[0]];
    let mut acc = 0.0;
    for w in vertices.windows(2) {
        acc += (w[1] - w[0]).norm();
        if acc >= s {
            break;
        }
        out.push(w[1]);
    }
    // (a polyline a little shorter than `s`, within the validator's tolerance, ends at `end`)
    if out.last() != Some(&end) {
        out.push(end);
    }
    out.reverse();
    out
}

/// Positions \[m\] of `n` elements laid along the polyline `vertices` \[m\] (world frame) at arc
/// lengths `spacing`, 2 `spacing`, ..., n `spacing` from its first vertex. Errors when the
/// polyline is shorter than n `spacing` (a tolerance of 1e-9 relative is allowed at the end).
pub fn lay_along_polyline(
    vertices: &[Vector3<f64>],
    spacing: f64,
    n: usize,
) -> Result<Vec<Vector3<f64>>, ShapeError> {
    lay_along_polyline_behind(vertices, spacing, n, 0.0)
}

/// As [`lay_along_polyline`] for a tether of which `behind` \[m\] is coiled on a drum at the first
/// vertex: element i at arc length i `spacing` - `behind`. The coiled elements (arc length
/// <= 0) lie behind the drum on the polyline's first segment produced backwards, where the
/// tether's drum law keeps them (docs/model.md, "Winch").
pub fn lay_along_polyline_behind(
    vertices: &[Vector3<f64>],
    spacing: f64,
    n: usize,
    behind: f64,
) -> Result<Vec<Vector3<f64>>, ShapeError> {
    if vertices.len() < 2 {
        return Err(ShapeError::TooFewVertices {
            count: vertices.len(),
        });
    }
    let total: f64 = vertices.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let need = spacing * n as f64 - behind;
    if total < need * (1.0 - 1e-9) {
        return Err(ShapeError::TooShort {
            length: total,
            need,
        });
    }
    // behind the drum: along the first segment that has a length
    let first_dir = vertices
        .windows(2)
        .find_map(|w| (w[1] - w[0]).try_normalize(0.0))
        .ok_or(ShapeError::NoDirection)?;
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    let mut seg_start = 0.0; // arc length at vertices[seg]
    for i in 1..=n {
        let s = spacing * i as f64 - behind;
        if s <= 0.0 {
            out.push(vertices[0] + first_dir * s);
            continue;
        }
        loop {
            let len = (vertices[seg + 1] - vertices[seg]).norm();
            if s <= seg_start + len || seg + 2 == vertices.len() {
                let f = if len > 0.0 {
                    (s - seg_start) / len
                } else {
                    0.0
                };
                out.push(vertices[seg] + (vertices[seg + 1] - vertices[seg]) * f.min(1.0));
                break;
            }
            seg_start += len;
            seg += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_are_spaced_by_arc_length_along_the_triangle() {
        let v = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(-43.30127, 0.0, -25.0),
            Vector3::new(0.0, 0.0, -50.0),
        ];
        let l = 100.0 / 102.0;
        let p = lay_along_polyline(&v, l, 101).unwrap();
        assert_eq!(p.len(), 101);
        assert!((p[0].norm() - l).abs() < 1e-9);
        // the last element is one link short of the fast end
        assert!(((p[100] - v[2]).norm() - l).abs() < 1e-4);
        assert!(lay_along_polyline(&v, 1.0, 101).is_err());
    }

    #[test]
    fn coiled_elements_lie_behind_the_drum_and_released_ones_at_their_arc_length() {
        let v = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(3.0, 0.0, -4.0)];
        // 10 elements of 1 m, 6.5 m coiled: elements 1..6 behind the drum, 7 at 0.5 m
        let p = lay_along_polyline_behind(&v, 1.0, 10, 6.5).unwrap();
        let dir = Vector3::new(0.6, 0.0, -0.8);
        for (i, pi) in p.iter().enumerate() {
            let s = (i + 1) as f64 - 6.5;
            assert!((pi - dir * s).norm() < 1e-12, "element {}: {pi}", i + 1);
        }
        // the released 3.5 m need a polyline of 3.5 m, not 10 m
        assert!(lay_along_polyline_behind(&v, 1.0, 10, 4.0).is_err());
    }
}
