//! The initial state: static equilibrium of the stuck blade at t = 0 (the paper starts in stick
//! but gives no state). The blade is pressed onto the glass quasi-statically, h_d growing from 0,
//! with the tip held where it first touched (θ = φ = −θ0); where the static bound |f| ≤ μ_max N
//! would be exceeded the tip slides with |f| = μ_max N. See MODEL.md.

use nalgebra::{Matrix4, Vector4};

use crate::error::SolveError;
use crate::model::blade::Model;
use crate::model::mode::Contact;
use crate::model::params::Params;
use crate::numeric::real::{Dual, Real};

/// The static state reached at full compression.
#[derive(Clone, Copy, Debug)]
pub struct Equilibrium {
    pub theta: f64,
    pub phi: f64,
    pub n: f64,
    pub f: f64,
    /// Tip position v3 (Eq. 6), the α of the stick state that follows.
    pub v3: f64,
    pub contact: Contact,
}

/// Number of continuation steps in h_d.
const LOAD_STEPS: usize = 16;
/// Newton iterations allowed per load step.
const NEWTON_MAX: usize = 30;

/// Residuals of the static equations at z = (θ, φ, N, f): Eqs. 2-4 at rest with ÿ = 0 (scaled
/// to O(1)), and either the stuck tip v3 = α or the sliding condition f = `slide` μ_max N.
/// Generic, so that dual numbers give the Jacobian exactly. The branch of Eq. 1 is that of z.
fn residual<T: Real>(m: &Model, z: &[T; 4], alpha: f64, slide: Option<f64>) -> [T; 4] {
    let [th, ph, n, f] = *z;
    let contact = Contact::of(th.re() + m.p.theta0(), m.theta_c);
    let zero = T::c(0.0);
    let crate::model::glass::Terms { rows: rw, tip, .. } =
        m.rows_with_holder(contact, [zero; 3], &[th, zero, ph, zero]);
    let v3 = tip.v3;
    let fs = m.p.k0 * m.p.l0;
    let ms = fs * m.p.l1;
    let last = match slide {
        None => (v3 - T::c(alpha)) / T::c(m.p.l1),
        Some(s) => (f - T::c(s * m.mu_max) * n) / T::c(fs),
    };
    [
        (rw.r[0] + rw.n[0] * n + rw.q[0] * f) / T::c(fs),
        (rw.r[1] + rw.n[1] * n + rw.q[1] * f) / T::c(ms),
        (rw.r[2] + rw.n[2] * n + rw.q[2] * f) / T::c(ms),
        last,
    ]
}

/// Newton's method on [`residual`], with its exact Jacobian (one dual evaluation per column)
/// and nalgebra's LU factorisation.
fn newton(m: &Model, z: &mut [f64; 4], alpha: f64, slide: Option<f64>) -> Result<(), SolveError> {
    for _ in 0..NEWTON_MAX {
        let r = residual(m, z, alpha, slide);
        if r.iter().all(|v| v.abs() < 1e-14) {
            return Ok(());
        }
        let mut jac = Matrix4::<f64>::zeros();
        for j in 0..4 {
            let zd: [Dual; 4] = std::array::from_fn(|i| Dual::new(z[i], if i == j { 1.0 } else { 0.0 }));
            let col = residual(m, &zd, alpha, slide);
            for i in 0..4 {
                jac[(i, j)] = col[i].d;
            }
        }
        let dz = jac
            .lu()
            .solve(&Vector4::from(r.map(|v| -v)))
            .ok_or_else(|| SolveError::InitialState { reason: "singular Jacobian of the static equations".into() })?;
        for i in 0..4 {
            z[i] += dz[i];
        }
        if !z.iter().all(|v| v.is_finite()) {
            break;
        }
    }
    let r = residual(m, z, alpha, slide);
    if r.iter().all(|v| v.abs() < 1e-10) {
        Ok(())
    } else {
        Err(SolveError::InitialState { reason: format!("Newton did not converge (residual {r:?})") })
    }
}

/// Presses the blade onto the glass and returns the static equilibrium at h_d.
pub fn press(p: &Params) -> Result<Equilibrium, SolveError> {
    let th0 = p.theta0();
    let mut z = [-th0, -th0, 0.0, 0.0];
    // First contact (h_d = 0, links along the global vertical): v3 of Eq. 6 at y = 0.
    let mut alpha = -(p.l0 + p.l1 + p.l2) * th0.sin();
    let mut model = Model::new(p);
    for step in 1..=LOAD_STEPS {
        let mut q = p.clone();
        q.h_d = p.h_d * step as f64 / LOAD_STEPS as f64;
        model = Model::new(&q);
        let guess = z;
        let at = |e: SolveError| match e {
            SolveError::InitialState { reason } => SolveError::InitialState {
                reason: format!(
                    "{reason} at h_d = {:.4e} m of {:.4e} m (the pressing path folds: the stuck blade has no nearby static state)",
                    q.h_d, p.h_d
                ),
            },
            e => e,
        };
        newton(&model, &mut z, alpha, None).map_err(at)?;
        if z[3].abs() > model.mu_max * z[2] {
            // The tip cannot stay: it slides until the friction is at its bound.
            let s = z[3].signum();
            z = guess;
            newton(&model, &mut z, alpha, Some(s)).map_err(at)?;
            alpha = residual_v3(&model, &z);
        }
    }
    let [theta, phi, n, f] = z;
    if n <= 0.0 {
        return Err(SolveError::InitialState { reason: format!("normal force N = {n:e} N is not positive") });
    }
    Ok(Equilibrium { theta, phi, n, f, v3: residual_v3(&model, &z), contact: Contact::of(theta + th0, model.theta_c) })
}

fn residual_v3(m: &Model, z: &[f64; 4]) -> f64 {
    m.rows_with_holder(Contact::Free, [0.0, 0.0, 0.0], &[z[0], 0.0, z[1], 0.0]).tip.v3
}

/// The static equilibrium on a compliant lip (MODEL.md, "A compliant lip"), in the flight
/// coordinates: z = [θ, 0, φ, 0, r, 0], the tip where [`press`] put it on rigid glass, sunk into
/// the lip until its force balances the blade.
#[derive(Clone, Copy, Debug)]
pub struct LipEquilibrium {
    pub z: [f64; 6],
    /// The normal and the static friction force (N).
    pub n: f64,
    pub f: f64,
    /// Where the tip is held along the glass (m): the α of the stick state that follows.
    pub v3: f64,
    pub contact: Contact,
}

/// Residuals of the static equations on the lip at u = (θ, φ, r, f): the flight equations at
/// rest with the holder still (scaled to O(1)) and N the lip's force at the penetration, and
/// the tip held at `alpha` or sliding with f = `slide` μ_max N.
fn lip_residual<T: Real>(m: &Model, u: &[T; 4], alpha: f64, slide: Option<f64>) -> [T; 4] {
    let [th, ph, r, f] = *u;
    let zero = T::c(0.0);
    let contact = Contact::of(th.re() + m.p.theta0(), m.theta_c);
    let rw = m.flight_rows(contact, [zero; 3], &[th, zero, ph, zero, r, zero]);
    let lip = m.lip.expect("a compliant lip");
    let n = lip.force(-rw.gap, zero, T::c(1.0));
    let fs = m.p.k0 * m.p.l0;
    let ms = fs * m.p.l1;
    let last = match slide {
        None => (rw.v3 - T::c(alpha)) / T::c(m.p.l1),
        Some(s) => (f - T::c(s * m.mu_max) * n) / T::c(fs),
    };
    let row = |i: usize| rw.rhs[i] + rw.g[i] * n + rw.tng[i] * f;
    [row(0) / T::c(ms), row(1) / T::c(ms), row(2) / T::c(fs), last]
}

/// Presses the blade onto a compliant lip: Newton's method on `lip_residual` from the rigid
/// equilibrium (the tip sunk in by the depth that carries its normal force), with the tip held
/// where the rigid one is, or sliding at the friction bound where holding it would need more.
pub fn press_lip(p: &Params) -> Result<LipEquilibrium, SolveError> {
    let rigid = press(p)?;
    let m = Model::new(p);
    let lip = m.lip.ok_or_else(|| SolveError::InitialState { reason: "the contact is rigid".into() })?;
    let x = [rigid.theta, 0.0, rigid.phi, 0.0];
    let (r, _) = m.head_on_glass(0.0, &x);
    let depth = (rigid.n / lip.k).powf(1.0 / lip.n);
    let mut u = [rigid.theta, rigid.phi, r + depth / m.c0, rigid.f];
    // A stiff lip carries round-off of the gap (1e-17 m) times k into the force's residual, so
    // Newton also stops where its step is at round-off of u.
    let floor = 1e-10f64.max(64.0 * f64::EPSILON * lip.k * p.l0 / (p.k0 * p.l0));
    let solve = |u: &mut [f64; 4], slide: Option<f64>| -> Result<(), SolveError> {
        for _ in 0..NEWTON_MAX {
            let res = lip_residual(&m, u, rigid.v3, slide);
            if res.iter().all(|v| v.abs() < 1e-14) {
                return Ok(());
            }
            let mut jac = Matrix4::<f64>::zeros();
            for j in 0..4 {
                let ud: [Dual; 4] = std::array::from_fn(|i| Dual::new(u[i], if i == j { 1.0 } else { 0.0 }));
                let col = lip_residual(&m, &ud, rigid.v3, slide);
                for i in 0..4 {
                    jac[(i, j)] = col[i].d;
                }
            }
            let du = jac.lu().solve(&Vector4::from(res.map(|v| -v))).ok_or_else(|| SolveError::InitialState {
                reason: "singular Jacobian of the static equations on the lip".into(),
            })?;
            for i in 0..4 {
                u[i] += du[i];
            }
        }
        let res = lip_residual(&m, u, rigid.v3, slide);
        if res.iter().all(|v| v.abs() < floor) {
            Ok(())
        } else {
            Err(SolveError::InitialState { reason: format!("Newton did not converge on the lip (residual {res:?})") })
        }
    };
    solve(&mut u, None)?;
    let normal = |u: &[f64; 4]| {
        let rw = m.flight_rows(Contact::Free, [0.0; 3], &[u[0], 0.0, u[1], 0.0, u[2], 0.0]);
        (lip.force(-rw.gap, 0.0, 1.0), rw.v3)
    };
    if u[3].abs() > m.mu_max * normal(&u).0 {
        let s = u[3].signum();
        solve(&mut u, Some(s))?;
    }
    let (n, v3) = normal(&u);
    if n <= 0.0 {
        return Err(SolveError::InitialState {
            reason: format!("normal force N = {n:e} N on the lip is not positive"),
        });
    }
    let [theta, phi, r, f] = u;
    Ok(LipEquilibrium {
        z: [theta, 0.0, phi, 0.0, r, 0.0],
        n,
        f,
        v3,
        contact: Contact::of(theta + p.theta0(), m.theta_c),
    })
}
