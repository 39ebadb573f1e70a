//! The units of the FMU variables (FMI 2.0 `UnitDefinitions`): each unit's exponents of the
//! SI base units and its display units. Shared by the variable table, which declares them,
//! and the controller's model file, whose signals name them.

/// A display unit: display value = factor · value + offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    /// Name.
    pub name: &'static str,
    /// Factor.
    pub factor: f64,
}

/// A unit definition: exponents of the SI base units and its display units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Name as used by the variables.
    pub name: &'static str,
    /// (base unit, exponent) pairs among kg, m, s, A, K, mol, cd, rad.
    pub base: &'static [(&'static str, i32)],
    /// Display units.
    pub display: &'static [DisplayUnit],
}

/// Every unit the variables may use.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "m",
        base: &[("m", 1)],
        display: &[DisplayUnit {
            name: "mm",
            factor: 1000.0,
        }],
    },
    Unit {
        name: "rad",
        base: &[("rad", 1)],
        display: &[DisplayUnit {
            name: "deg",
            factor: 180.0 / std::f64::consts::PI,
        }],
    },
    Unit {
        name: "m/s",
        base: &[("m", 1), ("s", -1)],
        display: &[DisplayUnit {
            name: "mm/s",
            factor: 1000.0,
        }],
    },
    Unit {
        name: "rad/s",
        base: &[("s", -1), ("rad", 1)],
        display: &[DisplayUnit {
            name: "deg/s",
            factor: 180.0 / std::f64::consts::PI,
        }],
    },
    Unit {
        name: "m/s2",
        base: &[("m", 1), ("s", -2)],
        display: &[],
    },
    Unit {
        name: "rad/s2",
        base: &[("rad", 1), ("s", -2)],
        display: &[],
    },
    Unit {
        name: "J",
        base: &[("kg", 1), ("m", 2), ("s", -2)],
        display: &[],
    },
    Unit {
        name: "N",
        base: &[("kg", 1), ("m", 1), ("s", -2)],
        display: &[DisplayUnit {
            name: "kN",
            factor: 1e-3,
        }],
    },
    Unit {
        name: "N.m",
        base: &[("kg", 1), ("m", 2), ("s", -2)],
        display: &[],
    },
    Unit {
        name: "N/m",
        base: &[("kg", 1), ("s", -2)],
        display: &[],
    },
    Unit {
        name: "N.m/m",
        base: &[("kg", 1), ("m", 1), ("s", -2)],
        display: &[],
    },
    Unit {
        name: "Pa",
        base: &[("kg", 1), ("m", -1), ("s", -2)],
        display: &[
            DisplayUnit {
                name: "MPa",
                factor: 1e-6,
            },
            DisplayUnit {
                name: "GPa",
                factor: 1e-9,
            },
        ],
    },
    Unit {
        name: "kg/m3",
        base: &[("kg", 1), ("m", -3)],
        display: &[],
    },
    Unit {
        name: "s",
        base: &[("s", 1)],
        display: &[DisplayUnit {
            name: "ms",
            factor: 1e3,
        }],
    },
    // dimensionless (quaternion components, strains, Poisson's ratios, tolerances): every
    // exponent of <BaseUnit> zero (FMI 2.0.2 §2.2.2; the attributes default to 0)
    Unit {
        name: "1",
        base: &[],
        display: &[],
    },
];
