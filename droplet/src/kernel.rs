//! The stepping loops behind [`crate::Spray::step`] and [`crate::Integrator::step`].
//!
//! Drops are processed in blocks of up to [`BLOCK`] lanes. A block's state is copied from the
//! interleaved `Vector3` arrays into local structure-of-arrays scratch, and each stage is a
//! straight loop over the lanes: the air is sampled in its own loop (an [`AirField`] may be an
//! opaque closure; a uniform one is sampled once per block), and the arithmetic loops have no
//! calls and no early exits, so that LLVM vectorises them. The last loop writes the new states
//! straight into the arrays. Range and finiteness checks are accumulated into one flag per
//! block; only when it fails is the first offending drop located, the old states of the drops
//! from it on restored from the scratch, and the error returned that a drop-by-drop loop would
//! return.
//!
//! Every lane does the same IEEE operations in the same order whether the loop runs vectorised
//! or scalar (Rust never fuses a multiply and an add on its own), so a drop's result depends
//! neither on its index nor on the block size: a single drop ([`crate::Integrator::step`],
//! block of one) gives the bits the parallel loop gives.

use nalgebra::Vector3;

use crate::air::AirField;
use crate::drag::{DragLaw, DragScales};
use crate::error::DropletError;
use crate::integrator::{Integrator, phi12_fast};
use crate::model::Model;
use crate::real::{Real, lit, to_f64};

/// Lanes per block in the parallel loop (a block's scratch stays in the L1 cache).
pub(crate) const BLOCK: usize = 64;

/// Step constants shared by all drops.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Consts<T> {
    rho_p: T,
    g: Vector3<T>,
    dt: T,
    /// 3 μ / (4 ρ_p): α = ca / D².
    ca: T,
    /// 1/μ.
    inv_mu: T,
    /// ρ_a/μ of the background air: β = cb D.
    cb: T,
    /// μ²/σ: We/Re² = cw / (ρ_a D).
    cw: T,
    /// μ²/(σ ρ_a) of the background air.
    cw_bg: T,
    /// 1 − ρ_a/ρ_p of the background air: g' = g · gf_bg.
    gf_bg: T,
    /// Background air density ρ_a (kg/m³).
    rho_bg: T,
}

impl<T: Real> Consts<T> {
    pub(crate) fn new(model: &Model<T>, dt: T) -> Self {
        let rho_a = model.air().density();
        let rho_p = model.liquid().density();
        let mu = model.air().viscosity();
        let cw = mu * mu / model.liquid().surface_tension();
        Self {
            rho_p,
            g: model.gravity(),
            dt,
            ca: lit::<T>(0.75) * mu / rho_p,
            inv_mu: T::one() / mu,
            cb: rho_a / mu,
            cw,
            cw_bg: cw / rho_a,
            gf_bg: T::one() - rho_a / rho_p,
            rho_bg: rho_a,
        }
    }

    /// Whether a local air density is in 0 < ρ_a < ρ_p (false for NaN).
    #[inline(always)]
    fn density_ok(&self, r: T) -> bool {
        r > T::zero() && r < self.rho_p
    }

    fn density_error(&self, r: T) -> DropletError {
        DropletError::InvalidParameter {
            field: "local air density from the air field (kg/m^3)",
            value: to_f64(r),
            allowed: format!(
                "finite, > 0 and < the drop density {} kg/m^3",
                to_f64(self.rho_p)
            ),
        }
    }

    fn unstable(&self, integ: Integrator, d: T) -> DropletError {
        DropletError::Unstable {
            integrator: integ.name(),
            dt: to_f64(self.dt),
            diameter: to_f64(d),
        }
    }
}

/// Three components per lane.
type Vec3Lanes<T, const N: usize> = [[T; N]; 3];

#[inline(always)]
fn get<T: Real, const N: usize>(a: &Vec3Lanes<T, N>, i: usize) -> Vector3<T> {
    Vector3::new(a[0][i], a[1][i], a[2][i])
}

#[inline(always)]
fn set<T: Real, const N: usize>(a: &mut Vec3Lanes<T, N>, i: usize, v: Vector3<T>) {
    a[0][i] = v.x;
    a[1][i] = v.y;
    a[2][i] = v.z;
}

#[inline(always)]
fn get4<T: Real, const N: usize>(a: &[[T; N]; 4], i: usize) -> [T; 4] {
    [a[0][i], a[1][i], a[2][i], a[3][i]]
}

#[inline(always)]
fn set4<T: Real, const N: usize>(a: &mut [[T; N]; 4], i: usize, f: [T; 4]) {
    for (k, fk) in f.into_iter().enumerate() {
        a[k][i] = fk;
    }
}

/// The air sampled at one point, in the form the arithmetic uses.
#[derive(Debug, Clone, Copy)]
struct AirSample<T> {
    /// Air velocity u_a (m/s).
    u: Vector3<T>,
    /// ρ_a/μ (s/m²): β = bs · D.
    bs: T,
    /// 1 − ρ_a/ρ_p: reduced gravity g' = g · gf.
    gf: T,
    /// We/Re² = ws / D / wd: (μ²/(σ ρ_a), 1) for the background air, (μ²/σ, ρ_a) for a local one.
    ws: T,
    wd: T,
    /// The density ρ_a (kg/m³), kept for the error message.
    rho: T,
}

impl<T: Real> AirSample<T> {
    /// Samples `air` at `p`; the flag is whether a local density is in range.
    #[inline(always)]
    fn at<A: AirField<T>>(c: &Consts<T>, air: &A, p: &Vector3<T>) -> (Self, bool) {
        let u = air.velocity(p);
        match air.density(p) {
            None => (
                Self {
                    u,
                    bs: c.cb,
                    gf: c.gf_bg,
                    ws: c.cw_bg,
                    wd: T::one(),
                    rho: c.rho_bg,
                },
                true,
            ),
            Some(r) => (
                Self {
                    u,
                    bs: r * c.inv_mu,
                    gf: T::one() - r / c.rho_p,
                    ws: c.cw,
                    wd: r,
                    rho: r,
                },
                c.density_ok(r),
            ),
        }
    }

    /// Drag scales of a drop of diameter `d` (`inv_d` = 1/d).
    #[inline(always)]
    fn scales(&self, c: &Consts<T>, d: T, inv_d: T) -> DragScales<T> {
        DragScales {
            alpha: c.ca * inv_d * inv_d,
            beta: self.bs * d,
            we_per_re2: self.ws * inv_d / self.wd,
        }
    }

    /// Reduced gravity g' = (1 − ρ_a/ρ_p) g (m/s²).
    #[inline(always)]
    fn g_eff(&self, c: &Consts<T>) -> Vector3<T> {
        c.g * self.gf
    }
}

/// [`AirSample`]s of a block, one per lane.
struct AirLanes<T, const N: usize> {
    u: Vec3Lanes<T, N>,
    bs: [T; N],
    gf: [T; N],
    ws: [T; N],
    wd: [T; N],
    rho: [T; N],
}

impl<T: Real, const N: usize> AirLanes<T, N> {
    fn new() -> Self {
        let z = [T::zero(); N];
        Self {
            u: [z; 3],
            bs: z,
            gf: z,
            ws: z,
            wd: z,
            rho: z,
        }
    }

    /// Samples `air` at the positions `x` of lanes `0..n`; returns whether every local density
    /// was in range.
    #[inline(always)]
    fn sample<A: AirField<T>>(
        &mut self,
        c: &Consts<T>,
        air: &A,
        x: &Vec3Lanes<T, N>,
        n: usize,
    ) -> bool {
        let mut ok = true;
        for i in 0..n.min(N) {
            let (a, good) = AirSample::at(c, air, &get(x, i));
            ok &= good;
            set(&mut self.u, i, a.u);
            self.bs[i] = a.bs;
            self.gf[i] = a.gf;
            self.ws[i] = a.ws;
            self.wd[i] = a.wd;
            self.rho[i] = a.rho;
        }
        ok
    }

    #[inline(always)]
    fn get(&self, i: usize) -> AirSample<T> {
        AirSample {
            u: get(&self.u, i),
            bs: self.bs[i],
            gf: self.gf[i],
            ws: self.ws[i],
            wd: self.wd[i],
            rho: self.rho[i],
        }
    }
}

/// Per-task scratch for blocks of `N` lanes.
pub(crate) struct Scratch<T, const N: usize> {
    x: Vec3Lanes<T, N>,
    v: Vec3Lanes<T, N>,
    d: [T; N],
    inv_d: [T; N],
    xm: Vec3Lanes<T, N>,
    vm: Vec3Lanes<T, N>,
    /// The exponential midpoint's (k, e, φ₁, φ₂) per lane.
    f: [[T; N]; 4],
    a0: AirLanes<T, N>,
    am: AirLanes<T, N>,
}

impl<T: Real, const N: usize> Scratch<T, N> {
    pub(crate) fn new() -> Self {
        let z = [T::zero(); N];
        Self {
            x: [z; 3],
            v: [z; 3],
            d: z,
            inv_d: z,
            xm: [z; 3],
            vm: [z; 3],
            f: [z; 4],
            a0: AirLanes::new(),
            am: AirLanes::new(),
        }
    }
}

/// Steps every drop of the slices (any length) block by block; on the first bad drop (in
/// index order) returns its error, with the drops before it stepped.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_slices<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>, const N: usize>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    pos: &mut [Vector3<T>],
    vel: &mut [Vector3<T>],
    diam: &[T],
    s: &mut Scratch<T, N>,
) -> Result<(), DropletError> {
    for ((xs, vs), ds) in pos.chunks_mut(N).zip(vel.chunks_mut(N)).zip(diam.chunks(N)) {
        let n = load(s, xs, vs, ds);
        let (xs, vs) = (&mut xs[..n], &mut vs[..n]);
        let done = if air.is_uniform() {
            uniform_block(integ, law, c, air, s, xs, vs)
        } else {
            split_block(integ, law, c, air, s, xs, vs)
        };
        if let Err((m, e)) = done {
            restore(s, xs, vs, m);
            return Err(e);
        }
    }
    Ok(())
}

/// Copies a block into the scratch; returns its length.
#[inline(always)]
fn load<T: Real, const N: usize>(
    s: &mut Scratch<T, N>,
    xs: &[Vector3<T>],
    vs: &[Vector3<T>],
    ds: &[T],
) -> usize {
    let n = ds.len().min(N).min(xs.len()).min(vs.len());
    for i in 0..n {
        set(&mut s.x, i, xs[i]);
        set(&mut s.v, i, vs[i]);
        s.d[i] = ds[i];
    }
    n
}

/// Puts the old state (kept in the scratch) back into the drops from lane `m` on.
#[cold]
fn restore<T: Real, const N: usize>(
    s: &Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
    m: usize,
) {
    for i in m..xs.len().min(vs.len()).min(N) {
        xs[i] = get(&s.x, i);
        vs[i] = get(&s.v, i);
    }
}

/// Whether a new state is finite (the check of a drop-by-drop loop).
#[inline(always)]
fn finite<T: Real>(x: &Vector3<T>, v: &Vector3<T>) -> bool {
    (x.sum() + v.sum()).is_finite()
}

/// One step of one drop with explicit Euler: v ← v + dt (k (u_a − v) + g'), x ← x + dt v_old.
#[inline(always)]
fn explicit_euler<T: Real, L: DragLaw<T> + ?Sized>(
    law: &L,
    c: &Consts<T>,
    x: Vector3<T>,
    v: Vector3<T>,
    d: T,
    a: &AirSample<T>,
) -> (Vector3<T>, Vector3<T>) {
    let sc = a.scales(c, d, T::one() / d);
    let w = a.u - v;
    let k = sc.rate(law, w.norm());
    let acc = w * k + a.g_eff(c);
    (x + v * c.dt, v + acc * c.dt)
}

/// One step of one drop with drag-implicit Euler: v ← u_a + b · s(|b|)/|b| with
/// b = v − u_a + dt g', then x ← x + dt v_new.
#[inline(always)]
fn implicit_euler<T: Real, L: DragLaw<T> + ?Sized>(
    law: &L,
    c: &Consts<T>,
    x: Vector3<T>,
    v: Vector3<T>,
    d: T,
    a: &AirSample<T>,
) -> (Vector3<T>, Vector3<T>) {
    let sc = a.scales(c, d, T::one() / d);
    let b = v - a.u + a.g_eff(c) * c.dt;
    let vn = a.u + b * law.implicit_slip_ratio(b.norm(), c.dt, &sc);
    (x + vn * c.dt, vn)
}

/// The exponential midpoint's predictor: drag-implicit Euler over dt/2 with the air at x_n;
/// returns (x_mid, v_mid).
#[inline(always)]
fn em_predict<T: Real, L: DragLaw<T> + ?Sized>(
    law: &L,
    c: &Consts<T>,
    x: Vector3<T>,
    v: Vector3<T>,
    d: T,
    inv_d: T,
    a0: &AirSample<T>,
) -> (Vector3<T>, Vector3<T>) {
    let h = c.dt * lit(0.5);
    let sc = a0.scales(c, d, inv_d);
    let b = v - a0.u + a0.g_eff(c) * h;
    let v_mid = a0.u + b * law.implicit_slip_ratio(b.norm(), h, &sc);
    (x + v_mid * h, v_mid)
}

/// The exponential midpoint's drag rate frozen at the midpoint (`v_mid`, air `am`) and the
/// exponential factors of the step: returns (k, e^{−k dt}, φ₁(k dt), φ₂(k dt)).
#[inline(always)]
fn em_rate<T: Real, L: DragLaw<T> + ?Sized>(
    law: &L,
    c: &Consts<T>,
    d: T,
    inv_d: T,
    v_mid: Vector3<T>,
    am: &AirSample<T>,
) -> [T; 4] {
    let sc = am.scales(c, d, inv_d);
    let k = sc.rate(law, (v_mid - am.u).norm());
    let z = k * c.dt;
    let (e, p1, p2) = phi12_fast(z);
    [k, e, p1, p2]
}

/// The exponential midpoint's step: the linear equation dv/dt = −k v + (k u_a + g') with the
/// rate and air frozen at the midpoint, solved exactly over dt from (x, v); returns
/// (x_{n+1}, v_{n+1}). `f` is [`em_rate`]'s result.
#[inline(always)]
fn em_update<T: Real>(
    c: &Consts<T>,
    x: Vector3<T>,
    v: Vector3<T>,
    f: [T; 4],
    am: &AirSample<T>,
) -> (Vector3<T>, Vector3<T>) {
    let [k, e, p1, p2] = f;
    let forcing = am.u * k + am.g_eff(c);
    let vn = v * e + forcing * (c.dt * p1);
    let xn = x + (v * p1 + forcing * (c.dt * p2)) * c.dt;
    (xn, vn)
}

/// A block in a uniform field: the air sampled once (at the block's first drop), then one
/// loop over the lanes on constants. On error nothing of the block is written, except as a
/// drop-by-drop loop would leave it (see [`fail`]).
#[inline(always)]
fn uniform_block<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>, const N: usize>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    s: &mut Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
) -> Result<(), (usize, DropletError)> {
    let n = xs.len().min(vs.len()).min(N);
    if n == 0 {
        return Ok(());
    }
    let (a, ok) = AirSample::at(c, air, &get(&s.x, 0));
    if !ok {
        return Err((0, c.density_error(a.rho)));
    }
    let ok = match integ {
        Integrator::ExplicitEuler => {
            lanes(s, xs, vs, |x, v, d| explicit_euler(law, c, x, v, d, &a))
        }
        Integrator::ImplicitEuler => {
            lanes(s, xs, vs, |x, v, d| implicit_euler(law, c, x, v, d, &a))
        }
        Integrator::ExponentialMidpoint => {
            // Three loops, as in the general case: one loop would not fit the SSE2 registers.
            for i in 0..n {
                let d = s.d[i];
                let inv_d = T::one() / d;
                s.inv_d[i] = inv_d;
                let (_, vm) = em_predict(law, c, get(&s.x, i), get(&s.v, i), d, inv_d, &a);
                set(&mut s.vm, i, vm);
            }
            for i in 0..n {
                let f = em_rate(law, c, s.d[i], s.inv_d[i], get(&s.vm, i), &a);
                set4(&mut s.f, i, f);
            }
            let mut ok = true;
            for i in 0..n {
                let (x, v) = (get(&s.x, i), get(&s.v, i));
                let (xn, vn) = em_update(c, x, v, get4(&s.f, i), &a);
                ok &= finite(&xn, &vn);
                xs[i] = xn;
                vs[i] = vn;
            }
            ok
        }
    };
    if ok {
        Ok(())
    } else {
        Err(fail(integ, c, s, None, xs, vs))
    }
}

/// Applies `f` to the state of every lane, writing the new state to the drops; returns
/// whether every new state is finite.
#[inline(always)]
fn lanes<T: Real, const N: usize, F>(
    s: &Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
    f: F,
) -> bool
where
    F: Fn(Vector3<T>, Vector3<T>, T) -> (Vector3<T>, Vector3<T>),
{
    let mut ok = true;
    let n = xs.len().min(vs.len()).min(N);
    for i in 0..n {
        let (xn, vn) = f(get(&s.x, i), get(&s.v, i), s.d[i]);
        ok &= finite(&xn, &vn);
        xs[i] = xn;
        vs[i] = vn;
    }
    ok
}

/// A block in a general field: each sampling of the air is its own loop (the field may be an
/// opaque function), the arithmetic loops between them have no calls and vectorise.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn split_block<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>, const N: usize>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    s: &mut Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
) -> Result<(), (usize, DropletError)> {
    let n = xs.len().min(vs.len()).min(N);
    let ok0 = s.a0.sample(c, air, &s.x, n);
    let mut ok = ok0;
    match integ {
        Integrator::ExplicitEuler | Integrator::ImplicitEuler => {
            for i in 0..n {
                let (x, v, d) = (get(&s.x, i), get(&s.v, i), s.d[i]);
                let a = s.a0.get(i);
                let (xn, vn) = if integ == Integrator::ExplicitEuler {
                    explicit_euler(law, c, x, v, d, &a)
                } else {
                    implicit_euler(law, c, x, v, d, &a)
                };
                ok &= finite(&xn, &vn);
                xs[i] = xn;
                vs[i] = vn;
            }
        }
        Integrator::ExponentialMidpoint => {
            for i in 0..n {
                let d = s.d[i];
                let inv_d = T::one() / d;
                s.inv_d[i] = inv_d;
                let (xm, vm) =
                    em_predict(law, c, get(&s.x, i), get(&s.v, i), d, inv_d, &s.a0.get(i));
                set(&mut s.xm, i, xm);
                set(&mut s.vm, i, vm);
            }
            if !ok0 {
                // A drop-by-drop loop never samples the air at a refused drop's midpoint.
                for i in 0..n {
                    if !c.density_ok(s.a0.rho[i]) {
                        let x = get(&s.x, i);
                        set(&mut s.xm, i, x);
                    }
                }
            }
            ok &= s.am.sample(c, air, &s.xm, n);
            for i in 0..n {
                let f = em_rate(law, c, s.d[i], s.inv_d[i], get(&s.vm, i), &s.am.get(i));
                set4(&mut s.f, i, f);
            }
            for i in 0..n {
                let (x, v) = (get(&s.x, i), get(&s.v, i));
                let (xn, vn) = em_update(c, x, v, get4(&s.f, i), &s.am.get(i));
                ok &= finite(&xn, &vn);
                xs[i] = xn;
                vs[i] = vn;
            }
        }
    }
    if ok {
        Ok(())
    } else {
        let mid = integ == Integrator::ExponentialMidpoint;
        Err(fail(integ, c, s, Some(mid), xs, vs))
    }
}

/// After a failed block: the first lane refused by a drop-by-drop loop — a local density out
/// of range at x_n, then at the midpoint (`sampled` = `Some(true)`; `None` for a uniform
/// field, checked before), or a non-finite new state (in `xs`, `vs`). Returns how many lanes
/// keep their new state (those before it, and a non-finite lane itself, as a drop-by-drop loop
/// leaves it) and the error.
#[cold]
#[inline(never)]
fn fail<T: Real, const N: usize>(
    integ: Integrator,
    c: &Consts<T>,
    s: &Scratch<T, N>,
    sampled: Option<bool>,
    xs: &[Vector3<T>],
    vs: &[Vector3<T>],
) -> (usize, DropletError) {
    let n = xs.len().min(vs.len()).min(N);
    for i in 0..n {
        if let Some(mid) = sampled {
            if !c.density_ok(s.a0.rho[i]) {
                return (i, c.density_error(s.a0.rho[i]));
            }
            if mid && !c.density_ok(s.am.rho[i]) {
                return (i, c.density_error(s.am.rho[i]));
            }
        }
        if !finite(&xs[i], &vs[i]) {
            return (i + 1, c.unstable(integ, s.d[i]));
        }
    }
    unreachable_block(integ, c, s, n)
}

/// A failed block in which no lane fails cannot happen; report the first drop as unstable
/// rather than panic.
fn unreachable_block<T: Real, const N: usize>(
    integ: Integrator,
    c: &Consts<T>,
    s: &Scratch<T, N>,
    n: usize,
) -> (usize, DropletError) {
    (n.min(N), c.unstable(integ, s.d[0]))
}
