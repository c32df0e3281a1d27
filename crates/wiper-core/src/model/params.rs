//! Model parameters in SI units (angles in degrees at the interface), with the Table 1 defaults,
//! one registry that names every parameter for the CLI, sweep specs and result columns, and validation.

use crate::error::ParamError;

/// An interval of allowed values: `(min, max)` with inclusive or exclusive ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The lower and the upper end.
    pub min: f64,
    pub max: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
}

impl Range {
    const fn closed(min: f64, max: f64) -> Self {
        Range { min, max, min_inclusive: true, max_inclusive: true }
    }
    /// Two decades either side of a Table 1 value: the envelope the property tests cover
    /// (`tests/properties/`), where the two-link model and its numerics were checked.
    const fn around(v: f64) -> Self {
        Range::closed(v / 100.0, v * 100.0)
    }
    /// Whether `v` is finite and inside the interval.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.min_inclusive { v >= self.min } else { v > self.min })
            && (if self.max_inclusive { v <= self.max } else { v < self.max })
    }
}

/// `v` rounded to 15 significant digits: the decimal it stands for (0.0045 for 0.002 + 5 · 0.0005,
/// which is 0.0045000000000000005 in binary; 100 × 6.4e-5 is 0.0064, not 0.0063999999999999994);
/// any other value moves by less than 5e-15 of itself.
pub fn decimal(v: f64) -> f64 {
    format!("{v:.14e}").parse().expect("a formatted number parses")
}

/// `v` for people: its [`decimal`], in scientific notation when small or large.
pub fn shown(v: f64) -> String {
    let r = decimal(v);
    if r != 0.0 && !(1e-3..1e5).contains(&r.abs()) { format!("{r:e}") } else { format!("{r}") }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let lo = if self.min_inclusive { '[' } else { '(' };
        let hi = if self.max_inclusive { ']' } else { ')' };
        let fmt = |v: f64| if v.is_infinite() { "inf".to_string() } else { shown(v) };
        write!(f, "{lo}{}, {}{hi}", fmt(self.min), fmt(self.max))
    }
}

/// One parameter as the user sees it: name, unit, default, allowed range, meaning.
#[derive(Clone, Copy, Debug)]
pub struct ParamInfo {
    /// Its name, as in specs, `--set` and the result columns.
    pub name: &'static str,
    /// Its unit (`1` for dimensionless).
    pub unit: &'static str,
    /// Its value in Table 1 (or the default where the paper gives none).
    pub default: f64,
    /// The values it may take.
    pub range: Range,
    /// What it is, with the equation of the paper that uses it.
    pub doc: &'static str,
    get: fn(&Params) -> f64,
    set: fn(&mut Params, f64),
}

impl ParamInfo {
    /// Its value in `p`.
    pub fn get(&self, p: &Params) -> f64 {
        (self.get)(p)
    }
}

macro_rules! params {
    ($( $(#[doc = $doc:literal])* $field:ident : $name:literal, $unit:literal, $default:expr, $range:expr; )*) => {
        /// Every parameter of the model (paper Table 1, plus the attack angle, θ_c, β1 and β2).
        /// Field names follow the paper; [`PARAMS`] gives the interface names (`theta0_deg`, `A`, …).
        #[derive(Clone, Debug, PartialEq)]
        pub struct Params {
            $( $(#[doc = $doc])* pub $field: f64, )*
            /// A tabulated shape Δθ0(y/(2a)) added to the attack angle along the stroke (none
            /// by default; not in the paper, MODEL.md "An attack angle along the stroke").
            pub profile: crate::model::profile::Profile,
            /// The contact of tip and glass (rigid, the paper's, by default; MODEL.md "A compliant lip").
            pub contact: crate::model::lip::ContactLaw,
        }

        impl Params {
            /// The values of Table 1, with θ₀ = 0° and θ_c = 20° (the paper gives no θ_c; see MODEL.md).
            pub fn table1() -> Self {
                Params {
                    $( $field: $default, )*
                    profile: crate::model::profile::Profile::none(),
                    contact: Default::default(),
                }
            }
        }

        /// The registry of all parameters, in Table 1 order.
        pub const PARAMS: &[ParamInfo] = &[
            $( ParamInfo {
                name: $name, unit: $unit, default: $default, range: $range,
                doc: concat!($($doc),*),
                get: |p| p.$field,
                set: |p, v| p.$field = v,
            }, )*
        ];
    };
}

params! {
    /// Mass of the head (kg, default 1.01e-2).
    m0: "m0", "kg", 1.01e-2, Range::around(1.01e-2);
    /// Mass of the first link, the neck (kg, default 6.4e-5).
    m1: "m1", "kg", 6.4e-5, Range::around(6.4e-5);
    /// Mass of the second link, the lip (kg, default 1.16e-5).
    m2: "m2", "kg", 1.16e-5, Range::around(1.16e-5);
    /// Moment of inertia of the first link about its centre of gravity (kg m², default 6.8e-11).
    i1: "i1", "kg m^2", 6.8e-11, Range::around(6.8e-11);
    /// Moment of inertia of the second link about its centre of gravity (kg m², default 2.8e-12).
    i2: "i2", "kg m^2", 2.8e-12, Range::around(2.8e-12);
    /// Original length of the head spring (m, default 2e-2).
    l0: "l0", "m", 2e-2, Range::around(2e-2);
    /// Length of the first link (m, default 3.15e-3).
    l1: "l1", "m", 3.15e-3, Range::around(3.15e-3);
    /// Length of the second link (m, default 1.53e-3).
    l2: "l2", "m", 1.53e-3, Range::around(1.53e-3);
    /// Distance from the top of the first link to its centre of gravity, l_s1 in Table 1 (m, default 1.37e-3).
    l_g1: "l_g1", "m", 1.37e-3, Range::around(1.37e-3);
    /// Distance from the top of the second link to its centre of gravity, l_s2 in Table 1 (m, default 7.64e-4).
    l_g2: "l_g2", "m", 7.64e-4, Range::around(7.64e-4);
    /// Spring constant of the head (N/m, default 39.2).
    k0: "k0", "N/m", 3.92e1, Range::around(3.92e1);
    /// Rotation stiffness of the first link without shoulder contact (N m/rad, default 7.1e-4).
    k11: "k11", "N m/rad", 7.1e-4, Range::around(7.1e-4);
    /// Rotation stiffness of the first link with shoulder contact (N m/rad, default 2.13e-2).
    k12: "k12", "N m/rad", 2.13e-2, Range::around(2.13e-2);
    /// Rotation stiffness of the second link (N m/rad, default 1.4e-3).
    k2: "k2", "N m/rad", 1.4e-3, Range::around(1.4e-3);
    /// Damping of the head (N s/m, default 8.2e-2).
    c0: "c0", "N s/m", 8.2e-2, Range::around(8.2e-2);
    /// Damping of the first link (N m s/rad, default 1.825e-7).
    c1: "c1", "N m s/rad", 1.825e-7, Range::around(1.825e-7);
    /// Damping of the second link (N m s/rad, default 5.451e-8).
    c2: "c2", "N m s/rad", 5.451e-8, Range::around(5.451e-8);
    /// Amplitude a of the holder motion y = a(1 - cos ωt), Eq. A14 (m, default 5e-2).
    amplitude: "amplitude", "m", 5e-2, Range::around(5e-2);
    /// Angular frequency ω of the holder motion (rad/s, default 2π/2.5).
    omega: "omega", "rad/s", 2.0 * std::f64::consts::PI / 2.5, Range::around(2.0 * std::f64::consts::PI / 2.5);
    /// Initial compression of the head spring (m, default 5e-3); must be below l0.
    h_d: "h_d", "m", 5e-3, Range::closed(1e-5, 0.5);
    /// Friction law Eq. 8: μ_d = A exp(-B|v̇3|) + E, μ_max = A + E (dimensionless, default 0.4).
    mu_a: "A", "1", 0.4, Range { min: 0.0, max: 2.0, min_inclusive: false, max_inclusive: true };
    /// Friction law Eq. 8: decay rate of μ_d with sliding speed (s/m, default 5).
    mu_b: "B", "s/m", 5.0, Range::closed(0.01, 1000.0);
    /// Friction law Eq. 8: high-speed limit of μ_d (dimensionless, default 0.2).
    mu_e: "E", "1", 0.2, Range { min: 0.0, max: 2.0, min_inclusive: false, max_inclusive: true };
    /// Baumgarte damping β1 of Eq. 47, in the paper's dimensionless time (Eq. 17) (1, default 0.01).
    beta1: "beta1", "1", 0.01, Range::closed(1e-4, 10.0);
    /// Baumgarte stiffness β2 of Eq. 47, in the paper's dimensionless time (Eq. 17) (1, default 0.01).
    beta2: "beta2", "1", 0.01, Range::closed(1e-4, 10.0);
    /// Attack angle θ0 between the blade's plane and the glass normal (degrees, default 0).
    theta0_deg: "theta0_deg", "deg", 0.0, Range::closed(-60.0, 60.0);
    /// Angle θ_c of θ+θ0 at which the shoulder touches the head, Eq. 1 (degrees, default 20; not in the paper).
    theta_c_deg: "theta_c_deg", "deg", 20.0, Range::closed(1.0, 60.0);
    /// Change of the attack angle along the stroke: θ0(y) = θ0 + swing · y/(2a), y the holder
    /// position, so θ0 + swing at the far end (degrees, default 0: constant; not in the paper,
    /// MODEL.md "An attack angle along the stroke").
    theta0_swing_deg: "theta0_swing_deg", "deg", 0.0, Range::closed(-120.0, 120.0);
    /// Coefficient of restitution e of the tip at an impact on rigid glass, energetic: the rebound
    /// returns e² of the normal work of compression (1, default 0: a rubber lip that does not
    /// bounce; only with `after_jump: continue` and `contact` rigid; MODEL.md "Landing").
    restitution: "restitution", "1", 0.0, Range::closed(0.0, 1.0);
    /// Stiffness k of a compliant lip (N/m for kelvin_voigt, N/m^n for hunt_crossley; default 2e4:
    /// the tip sinks 9.8 µm under Table 1's preload k0 h_d = 0.196 N; MODEL.md "A compliant lip").
    contact_stiffness: "contact_stiffness", "N/m^n", 2e4, Range::closed(1e2, 1e10);
    /// Damping ratio ζ of a Kelvin-Voigt lip, N = k δ + 2 ζ √(k m) δ̇, m the tip's effective normal
    /// mass (1, default 0.15: half the loss factor 0.3 of wiper rubber; also stiff_limit's impacts).
    contact_damping_ratio: "contact_damping_ratio", "1", 0.15, Range::closed(0.0, 100.0);
    /// Exponent n of a Hunt-Crossley lip, N = k δ^n (1 + d δ̇) (1, default 1.5: Hertz's).
    contact_exponent: "contact_exponent", "1", 1.5, Range::closed(1.0, 3.0);
    /// Dissipation d of a Hunt-Crossley lip (s/m, default 2: restitution ≈ 1 − 2 d v/3 = 0.93 at 5 cm/s).
    contact_dissipation: "contact_dissipation", "s/m", 2.0, Range::closed(0.0, 1e3);
}

/// The groups of parameters whose allowed values depend on one another ([`Params::validate`]'s
/// relations: the spring's compression and length, each link's centre of gravity and length,
/// the attack angle along the stroke); any other parameter is valid or not by its range alone.
/// (The attack-angle table, not a parameter, joins the last group.)
pub const RELATED: &[&[&str]] =
    &[&["h_d", "l0"], &["l_g1", "l1"], &["l_g2", "l2"], &["theta0_deg", "theta0_swing_deg"]];

/// Looks a parameter up by its interface name.
pub fn param_info(name: &str) -> Option<&'static ParamInfo> {
    PARAMS.iter().find(|p| p.name == name)
}

/// The parameter name closest to `name` (edit distance), for "did you mean" messages.
pub fn closest_name(name: &str) -> Option<&'static str> {
    let lower = name.to_lowercase();
    if let Some(p) = PARAMS.iter().filter(|p| p.name.to_lowercase().starts_with(&lower)).min_by_key(|p| p.name.len()) {
        return Some(p.name);
    }
    PARAMS
        .iter()
        .map(|p| (edit_distance(&name.to_lowercase(), &p.name.to_lowercase()), p.name))
        .min()
        .filter(|(d, _)| *d <= 3.max(name.len() / 2))
        .map(|(_, n)| n)
}

/// Levenshtein distance of two strings.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            cur.push((prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

impl Params {
    /// Sets a parameter by interface name, checking nothing but the name (see [`Params::validate`]);
    /// −0.0 is stored as 0.0.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let info = param_info(name).ok_or_else(|| ParamError::Unknown {
            name: name.to_string(),
            suggestion: closest_name(name).map(str::to_string),
        })?;
        // −0.0 and 0.0 are one physical value, and must give one run id.
        (info.set)(self, if value == 0.0 { 0.0 } else { value });
        Ok(())
    }

    /// Reads a parameter by interface name.
    pub fn get(&self, name: &str) -> Option<f64> {
        param_info(name).map(|i| i.get(self))
    }

    /// Checks every value against its range, and the relations between parameters.
    pub fn validate(&self) -> Result<(), ParamError> {
        for info in PARAMS {
            let v = info.get(self);
            if !info.range.contains(v) {
                let mm = info.range.contains(v * 1e-3);
                return Err(ParamError::out_of_range(info.name, v, info.range.to_string(), info.unit, mm));
            }
        }
        let rel = |name, value, range: String, why| ParamError::Relation { name, value, range, why };
        if self.h_d >= self.l0 {
            return Err(rel(
                "h_d",
                self.h_d,
                format!("(0, l0 = {})", self.l0),
                "the head spring cannot be compressed beyond its length",
            ));
        }
        if self.l_g1 > self.l1 {
            return Err(rel(
                "l_g1",
                self.l_g1,
                format!("(0, l1 = {}]", self.l1),
                "the centre of gravity lies on the link",
            ));
        }
        if self.l_g2 > self.l2 {
            return Err(rel(
                "l_g2",
                self.l_g2,
                format!("(0, l2 = {}]", self.l2),
                "the centre of gravity lies on the link",
            ));
        }
        // Along the whole stroke, with the table's shape (at its points and between them).
        let along = |s: f64| self.theta0_deg + self.theta0_swing_deg * s + self.profile.eval(s)[0];
        let worst =
            (0..=400).map(|i| along(f64::from(i) / 400.0)).chain(self.profile.points().iter().map(|q| along(q.0)));
        let end = worst.fold(0.0f64, |w, v| if v.abs() > w.abs() { v } else { w });
        if !(-60.0..=60.0).contains(&end) {
            let why = "the attack angle along the stroke (θ0 + swing · y/(2a) + the profile's shape) must stay within [-60, 60] deg";
            if !self.profile.is_none() {
                return Err(rel("profile", end, "[-60, 60] deg at every point of the stroke".into(), why));
            }
            return Err(rel(
                "theta0_swing_deg",
                self.theta0_swing_deg,
                format!("[{}, {}]", -60.0 - self.theta0_deg, 60.0 - self.theta0_deg),
                why,
            ));
        }
        Ok(())
    }

    /// Attack angle θ0 in radians (at the start of the stroke, y = 0).
    pub fn theta0(&self) -> f64 {
        self.theta0_deg.to_radians()
    }
    /// Shoulder-contact angle θ_c in radians.
    pub fn theta_c(&self) -> f64 {
        self.theta_c_deg.to_radians()
    }
    /// Maximum static friction coefficient μ_max = A + E (Eq. 9).
    pub fn mu_max(&self) -> f64 {
        self.mu_a + self.mu_e
    }
    /// Representative time T = sqrt((I2 + m2 l_g2²)/k2) of Eq. 17 (s); the unit of β1, β2.
    pub fn time_scale(&self) -> f64 {
        ((self.i2 + self.m2 * self.l_g2 * self.l_g2) / self.k2).sqrt()
    }
    /// Holder round-trip period 2π/ω (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_is_valid_and_names_are_unique_ignoring_case() {
        Params::table1().validate().unwrap();
        let mut names: Vec<String> = PARAMS.iter().map(|p| p.name.to_lowercase()).collect();
        names.sort();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n);
    }

    #[test]
    fn set_get_roundtrip_and_suggestion() {
        let mut p = Params::table1();
        p.set("theta0_deg", 10.0).unwrap();
        assert_eq!(p.get("theta0_deg"), Some(10.0));
        assert_eq!(p.theta0_deg, 10.0);
        let e = p.set("theta0", 1.0).unwrap_err().to_string();
        assert!(e.contains("theta0_deg"), "{e}");
        assert_eq!(closest_name("hd"), Some("h_d"));
    }

    #[test]
    fn each_relation_names_a_parameter_of_its_group() {
        for (name, v, partner) in
            [("h_d", 0.03, "l0"), ("l_g1", 4e-3, "l1"), ("l_g2", 2e-3, "l2"), ("theta0_swing_deg", 61.0, "theta0_deg")]
        {
            let mut p = Params::table1();
            p.set(name, v).unwrap();
            let Err(ParamError::Relation { name: n, .. }) = p.validate() else { panic!("{name}: not a relation") };
            assert!(RELATED.iter().any(|g| g.contains(&n) && g.contains(&partner)), "{n} with {partner}");
        }
    }

    #[test]
    fn every_kind_of_bad_value_is_rejected_with_its_name() {
        for (name, v) in [
            ("m0", 0.0),
            ("i2", -1.0),
            ("l1", f64::NAN),
            ("k12", f64::INFINITY),
            ("c1", -1e-9),
            ("A", 0.0),
            ("B", -5.0),
            ("E", 0.0),
            ("theta0_deg", 61.0),
            ("theta0_deg", -95.0),
            ("theta_c_deg", 0.0),
            ("k0", 1e-300),
            ("k2", 1e-300),
            ("beta1", 100.0),
            ("B", 0.0),
            ("h_d", 0.03),
            ("l_g2", 2e-3),
            ("omega", 0.0),
            ("theta0_swing_deg", 61.0),
            ("theta0_swing_deg", f64::NAN),
            ("contact_stiffness", 1.0),
            ("contact_damping_ratio", -0.1),
        ] {
            let mut p = Params::table1();
            p.set(name, v).unwrap();
            let e = p.validate().expect_err(name).to_string();
            assert!(e.contains(name), "{name}: {e}");
        }
    }
}
