//! Shared helpers of the validation tests: the PVS reference CSVs and environments.
#![allow(dead_code)]

use nalgebra::Vector3;
use undertow_core::Env;
use undertow_core::{Current, Water};

/// A reference CSV: `#` comment lines, a header, numeric rows.
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    pub fn load(path: &str) -> Csv {
        let full = format!("{}/../../assets/data/{path}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{full}: {e}"));
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header = lines
            .next()
            .expect("header")
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|s| s.trim().parse().unwrap()).collect())
            .collect();
        Csv { header, rows }
    }

    pub fn col(&self, name: &str) -> Vec<f64> {
        let j = self.header.iter().position(|h| h == name).expect(name);
        self.rows.iter().map(|r| r[j]).collect()
    }
}

/// Sea water at rest (PVS: g = 9.81 m/s², ρ = 1025 kg/m³) with a uniform current [m/s], world.
pub fn sea(current_w: Vector3<f64>) -> Env {
    Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1025.0,
            current: Current::Uniform(current_w),
        }),
    }
}

/// Water of density `rho` [kg/m³] at rest.
pub fn still_water(rho: f64) -> Env {
    Env {
        gravity: 9.81,
        water: Some(Water {
            density: rho,
            current: Current::Uniform(Vector3::zeros()),
        }),
    }
}
