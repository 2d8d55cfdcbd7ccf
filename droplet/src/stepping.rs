//! The blocked stepping loops behind [`crate::Spray::step`] and [`crate::Integrator::step`].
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
use crate::drag::{DragLaw, dispatch};
use crate::error::{DropletError, positive};
use crate::exchange::Sink;
use crate::integrator::{
    Integrator, em_finish, em_newton_ratio, em_newton_start, em_predict, em_rate, em_slip,
    em_update, explicit_euler, implicit_euler,
};
use crate::model::Model;
use crate::phi::phi12_fast;
use crate::real::{Real, lit, to_f64};
use crate::sample::{AirLanes, AirSample, Consts, Vec3Lanes, get, get4, set, set4};
use crate::slip::{DensityCells, DensityTable, SlipTable, SlipTables, below_cap, for_step};
use crate::solve::NewtonState;

/// Lanes per block in the parallel loop (a block's scratch stays in the L1 cache).
pub(crate) const BLOCK: usize = 64;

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
/// index order) returns its error, with the drops before it stepped. `sink` receives, for drop
/// `i` of the slices, the drag part of its velocity change and its drag rate (`()` for none).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_slices<
    T: Real,
    L: DragLaw<T> + ?Sized,
    A: AirField<T>,
    S: Sink<T>,
    const N: usize,
>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    pos: &mut [Vector3<T>],
    vel: &mut [Vector3<T>],
    diam: &[T],
    s: &mut Scratch<T, N>,
    sink: &mut S,
    slip: Option<&SlipTables>,
) -> Result<(), DropletError> {
    for (b, ((xs, vs), ds)) in pos
        .chunks_mut(N)
        .zip(vel.chunks_mut(N))
        .zip(diam.chunks(N))
        .enumerate()
    {
        let n = load(s, xs, vs, ds);
        let (xs, vs) = (&mut xs[..n], &mut vs[..n]);
        let done = if air.is_uniform() {
            uniform_block(integ, law, c, air, s, xs, vs, sink, b * N, slip)
        } else {
            split_block(integ, law, c, air, s, xs, vs, sink, b * N, slip)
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

/// A block in a uniform field: the air sampled once (at the block's first drop), then one
/// loop over the lanes on constants. On error nothing of the block is written, except as a
/// drop-by-drop loop would leave it (see [`fail`]). Lane `i` goes to `sink` as drop
/// `base + i`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn uniform_block<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>, S: Sink<T>, const N: usize>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    s: &mut Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
    sink: &mut S,
    base: usize,
    slip: Option<&SlipTables>,
) -> Result<(), (usize, DropletError)> {
    let n = xs.len().min(vs.len()).min(N);
    if n == 0 {
        return Ok(());
    }
    let (a, ok) = AirSample::at(c, air, &get(&s.x, 0));
    if !ok {
        return Err((0, c.density_error(a.rho)));
    }
    let gdt = a.g_eff(c) * c.dt;
    let ok = match integ {
        Integrator::ExplicitEuler => lanes(s, xs, vs, sink, base, gdt, |x, v, d| {
            explicit_euler(law, c, x, v, d, &a)
        }),
        Integrator::ImplicitEuler => lanes(s, xs, vs, sink, base, gdt, |x, v, d| {
            implicit_euler(law, c, x, v, d, &a)
        }),
        Integrator::ExponentialMidpoint => {
            // Three loops, as in the general case: one loop would not fit the SSE2 registers.
            match predict(law, c, s, n, |_, _| a, slip) {
                // In uniform air the midpoint's slip is the predictor's: its rate is the
                // table's α C*.
                Some((ok, all_ok)) => rate_from_table(law, c, s, n, |_, _| a, &ok, all_ok),
                None => rate(law, c, s, n, |_, _| a),
            }
            let mut ok = true;
            for i in 0..n {
                let (x, v) = (get(&s.x, i), get(&s.v, i));
                let (xn, vn) = em_update(c, x, v, get4(&s.f, i), &a);
                ok &= finite(&xn, &vn);
                xs[i] = xn;
                vs[i] = vn;
                if S::ON {
                    sink.put(base + i, (vn - v) - gdt, s.f[0][i]);
                }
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

/// Applies `f` to the state of every lane, writing the new state to the drops (and, with
/// the reduced gravity's velocity change `gdt` = g' dt, the drag part of the change and the
/// rate to `sink`); returns whether every new state is finite.
#[inline(always)]
fn lanes<T: Real, S: Sink<T>, const N: usize, F>(
    s: &Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
    sink: &mut S,
    base: usize,
    gdt: Vector3<T>,
    f: F,
) -> bool
where
    F: Fn(Vector3<T>, Vector3<T>, T) -> (Vector3<T>, Vector3<T>, T),
{
    let mut ok = true;
    let n = xs.len().min(vs.len()).min(N);
    for i in 0..n {
        let v = get(&s.v, i);
        let (xn, vn, k) = f(get(&s.x, i), v, s.d[i]);
        ok &= finite(&xn, &vn);
        xs[i] = xn;
        vs[i] = vn;
        if S::ON {
            sink.put(base + i, (vn - v) - gdt, k);
        }
    }
    ok
}

/// A block in a general field: each sampling of the air is its own loop (the field may be an
/// opaque function), the arithmetic loops between them have no calls and vectorise. Lane `i`
/// goes to `sink` as drop `base + i`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn split_block<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>, S: Sink<T>, const N: usize>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    s: &mut Scratch<T, N>,
    xs: &mut [Vector3<T>],
    vs: &mut [Vector3<T>],
    sink: &mut S,
    base: usize,
    slip: Option<&SlipTables>,
) -> Result<(), (usize, DropletError)> {
    let n = xs.len().min(vs.len()).min(N);
    let ok0 = s.a0.sample(c, air, &s.x, n);
    let mut ok = ok0;
    match integ {
        Integrator::ExplicitEuler | Integrator::ImplicitEuler => {
            for i in 0..n {
                let (x, v, d) = (get(&s.x, i), get(&s.v, i), s.d[i]);
                let a = s.a0.get(i);
                let (xn, vn, k) = if integ == Integrator::ExplicitEuler {
                    explicit_euler(law, c, x, v, d, &a)
                } else {
                    implicit_euler(law, c, x, v, d, &a)
                };
                ok &= finite(&xn, &vn);
                xs[i] = xn;
                vs[i] = vn;
                if S::ON {
                    sink.put(base + i, (vn - v) - a.g_eff(c) * c.dt, k);
                }
            }
        }
        Integrator::ExponentialMidpoint => {
            predict(law, c, s, n, |s, i| s.a0.get(i), slip);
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
            rate(law, c, s, n, |s, i| s.am.get(i));
            for i in 0..n {
                let (x, v) = (get(&s.x, i), get(&s.v, i));
                let am = s.am.get(i);
                let (xn, vn) = em_update(c, x, v, get4(&s.f, i), &am);
                ok &= finite(&xn, &vn);
                xs[i] = xn;
                vs[i] = vn;
                if S::ON {
                    sink.put(base + i, (vn - v) - am.g_eff(c) * c.dt, s.f[0][i]);
                }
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

/// Newton iterations of the predictor's lane-wise implicit solve (enough for most drops at
/// steps of a few milliseconds; the rest are finished by the scalar solve).
const LANE_ITERATIONS: usize = 2;

/// The exponential midpoint's predictor for lanes `0..n`: writes 1/D, the midpoint position
/// and velocity. `air(s, i)` is the air at lane `i`'s position.
///
/// For a law with [`DragLaw::lane_newton`], the Newton iteration of the implicit half step
/// runs stage by stage over all lanes — the start, then [`LANE_ITERATIONS`] iterations, each a
/// loop over the lanes with independent iterations, into local arrays (which, unlike the
/// scratch, provably alias no table the law reads, so each loop vectorises with its gathers
/// and the lanes' dependency chains overlap) — and the lanes it left unconverged are solved
/// again by the scalar iteration. A converged lane has the bits of the scalar solve (the same
/// [`NewtonState`] steps), so the result is that of [`em_predict`] either way.
///
/// With a [`SlipTable`] (the law of [`crate::Drag::spray_default`]), the half step's slip ratio
/// is looked up instead, 1/(1 + h α C*), for every lane the table covers; the others take the
/// path above. Returns then whether each lane used the table (and whether all did), and has
/// written the table's drag rate α C* (1/s) of those lanes into the scratch's `f[0]`.
#[inline(always)]
fn predict<T: Real, L: DragLaw<T> + ?Sized, const N: usize, F>(
    law: &L,
    c: &Consts<T>,
    s: &mut Scratch<T, N>,
    n: usize,
    air: F,
    slip: Option<&SlipTables>,
) -> Option<([bool; N], bool)>
where
    F: Fn(&Scratch<T, N>, usize) -> AirSample<T>,
{
    let n = n.min(N);
    if let Some(t) = slip {
        return Some(predict_from_table(law, c, s, n, air, t));
    }
    if !law.lane_newton() {
        for i in 0..n {
            let d = s.d[i];
            let inv_d = T::one() / d;
            s.inv_d[i] = inv_d;
            let (x, v) = (get(&s.x, i), get(&s.v, i));
            let (xm, vm) = em_predict(law, c, x, v, d, inv_d, &air(s, i));
            set(&mut s.xm, i, xm);
            set(&mut s.vm, i, vm);
        }
        return None;
    }
    let z = [T::zero(); N];
    let (mut b, mut inv) = ([z; 3], z);
    let (mut beta, mut w) = (z, z);
    let (mut st_s, mut st_lo, mut st_hi, mut st_r, mut st_ha) = (z, z, z, z, z);
    let mut done = [true; N];
    for i in 0..n {
        let d = s.d[i];
        let inv_d = T::one() / d;
        let (bi, r, sc) = em_slip(c, get(&s.v, i), d, inv_d, &air(s, i));
        let st = em_newton_start(law, c, r, &sc);
        inv[i] = inv_d;
        set(&mut b, i, bi);
        (beta[i], w[i]) = (sc.beta, sc.we_per_re2);
        (st_s[i], st_lo[i], st_hi[i], st_r[i], st_ha[i]) = (st.s, st.lo, st.hi, st.r, st.ha);
        done[i] = st.done;
    }
    for _ in 0..LANE_ITERATIONS {
        for i in 0..n {
            let mut st = NewtonState {
                s: st_s[i],
                lo: st_lo[i],
                hi: st_hi[i],
                r: st_r[i],
                ha: st_ha[i],
                done: done[i],
            };
            let (cd, cd1) = law.cd_re(beta[i] * st.s, w[i]);
            st.step(cd, cd1);
            (st_s[i], st_lo[i], st_hi[i], done[i]) = (st.s, st.lo, st.hi, st.done);
        }
    }
    let mut all_done = true;
    for i in 0..n {
        let st = NewtonState {
            s: st_s[i],
            lo: st_lo[i],
            hi: st_hi[i],
            r: st_r[i],
            ha: st_ha[i],
            done: done[i],
        };
        let (xm, vm) = em_finish(
            c,
            get(&s.x, i),
            get(&b, i),
            em_newton_ratio(&st),
            &air(s, i),
        );
        set(&mut s.xm, i, xm);
        set(&mut s.vm, i, vm);
        all_done &= done[i];
    }
    s.inv_d = inv;
    if !all_done {
        for i in 0..n {
            if !done[i] {
                let (x, v) = (get(&s.x, i), get(&s.v, i));
                let (xm, vm) = em_predict(law, c, x, v, s.d[i], s.inv_d[i], &air(s, i));
                set(&mut s.xm, i, xm);
                set(&mut s.vm, i, vm);
            }
        }
    }
    None
}

/// [`predict`] with the tables `t`: one loop over the lanes, each a lookup of C* at (D, |b|)
/// (no branch) — in the background air's table, or, for a lane whose air has a local density
/// in the [`DensityTable`]'s band, in that table at (D, |b| ρ_a/ρ_bg, ρ_a) — then the lanes
/// outside the tables (D or |b| out of range, the deformation's cap reachable, or a local
/// density outside the band) solved by [`em_predict`] as without a table. Which table a lane
/// uses depends on its own air alone, so its result does not depend on the block.
#[inline(always)]
fn predict_from_table<T: Real, L: DragLaw<T> + ?Sized, const N: usize, F>(
    law: &L,
    c: &Consts<T>,
    s: &mut Scratch<T, N>,
    n: usize,
    air: F,
    t: &SlipTables,
) -> ([bool; N], bool)
where
    F: Fn(&Scratch<T, N>, usize) -> AirSample<T>,
{
    let n = n.min(N);
    let cells = t.bg.cells();
    let h = c.dt * lit(0.5);
    let z = [T::zero(); N];
    let (mut b, mut alpha) = ([z; 3], z);
    let (mut cell, mut u, mut v) = ([0u32; N], [0f64; N], [0f64; N]);
    let mut ok = [false; N];
    let mut all_ok = true;
    // Whether a lane's air is the background's (the only case before the density table).
    let mut bg = [true; N];
    let mut all_bg = true;
    for i in 0..n {
        let a = air(s, i);
        bg[i] = (a.bs == c.cb) & (a.w == c.cw_bg);
        all_bg &= bg[i];
    }
    let mut cs = [0f64; N];
    if all_bg {
        // Three loops: the slip and the cell (integer and float arithmetic on the lanes), the
        // lookup (16 gathers a lane), the midpoint.
        for i in 0..n {
            let d = s.d[i];
            let inv_d = T::one() / d;
            let a = air(s, i);
            let (bi, r, sc) = em_slip(c, get(&s.v, i), d, inv_d, &a);
            let (k, ui, vi, inside) = SlipTable::locate(to_f64(d), to_f64(r));
            let good = inside & below_cap(to_f64(sc.beta * r), to_f64(sc.we_per_re2));
            ok[i] = good;
            all_ok &= good;
            set(&mut b, i, bi);
            (s.inv_d[i], alpha[i]) = (inv_d, sc.alpha);
            (cell[i], u[i], v[i]) = (k, ui, vi);
        }
        interpolate_lanes(cells, &cell, &u, &v, &mut cs, n);
    } else {
        let dcells = t.density().cells();
        let (mut kr, mut xr) = ([0u32; N], [0f64; N]);
        let mut any_bg = false;
        for i in 0..n {
            let d = s.d[i];
            let inv_d = T::one() / d;
            let a = air(s, i);
            let (bi, r, sc) = em_slip(c, get(&s.v, i), d, inv_d, &a);
            // The background's Re_r at r_eff: r_eff = r (ρ_a/μ)/(ρ_bg/μ).
            let r_eff = to_f64(r) * (to_f64(a.bs) / to_f64(c.cb));
            let rl = if bg[i] { to_f64(r) } else { r_eff };
            let (k, ui, vi, inside) = SlipTable::locate(to_f64(d), rl);
            let (ki, xi, in_rho) = DensityTable::locate_rho(to_f64(a.rho));
            let good =
                inside & below_cap(to_f64(sc.beta * r), to_f64(sc.we_per_re2)) & (bg[i] | in_rho);
            ok[i] = good;
            all_ok &= good;
            any_bg |= bg[i];
            set(&mut b, i, bi);
            (s.inv_d[i], alpha[i]) = (inv_d, sc.alpha);
            (cell[i], u[i], v[i]) = (k, ui, vi);
            (kr[i], xr[i]) = (ki, xi);
        }
        interpolate_density_lanes(dcells, &cell, &u, &v, &kr, &xr, &mut cs, n);
        if any_bg {
            let mut cb = [0f64; N];
            interpolate_lanes(cells, &cell, &u, &v, &mut cb, n);
            for i in 0..n {
                cs[i] = if bg[i] { cb[i] } else { cs[i] };
            }
        }
    }
    for i in 0..n {
        let ki = alpha[i] * lit::<T>(cs[i]);
        let (xm, vm) = em_finish(
            c,
            get(&s.x, i),
            get(&b, i),
            T::one() / (T::one() + h * ki),
            &air(s, i),
        );
        set(&mut s.xm, i, xm);
        set(&mut s.vm, i, vm);
        s.f[0][i] = ki;
    }
    // The block-level test keeps the compiler from running the fallback masked on every lane.
    if !all_ok {
        for i in 0..n {
            if !ok[i] {
                let (x, v) = (get(&s.x, i), get(&s.v, i));
                let (xm, vm) = em_predict(law, c, x, v, s.d[i], s.inv_d[i], &air(s, i));
                set(&mut s.xm, i, xm);
                set(&mut s.vm, i, vm);
            }
        }
    }
    (ok, all_ok)
}

/// The [`DensityTable`]'s C* for lanes `0..n` (cells and positions in (D, r_eff) and in ρ_a);
/// out of line, as [`interpolate_lanes`].
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn interpolate_density_lanes<const N: usize>(
    cells: &DensityCells,
    cell: &[u32; N],
    u: &[f64; N],
    v: &[f64; N],
    kr: &[u32; N],
    xr: &[f64; N],
    cs: &mut [f64; N],
    n: usize,
) {
    for i in 0..n.min(N) {
        cs[i] = DensityTable::interpolate(cells, cell[i], u[i], v[i], kr[i], xr[i]);
    }
}

/// The table's C* at the cells `cell` and positions (`u`, `v`) of lanes `0..n`. Not inlined,
/// so that it is compiled for the baseline target and not inside the runtime-dispatched
/// AVX-512 function: there LLVM loads the 16 coefficients of a lane's cell with 16 gathers
/// across lanes, which costs more than loading each lane's cell (two cache lines) with plain
/// loads. Same IEEE operations either way.
#[inline(never)]
fn interpolate_lanes<const N: usize>(
    cells: &[[f64; 16]; crate::slip::cells(crate::slip::BD, crate::slip::BR)],
    cell: &[u32; N],
    u: &[f64; N],
    v: &[f64; N],
    cs: &mut [f64; N],
    n: usize,
) {
    for i in 0..n.min(N) {
        cs[i] = SlipTable::interpolate(cells, cell[i], u[i], v[i]);
    }
}

/// [`rate`] in uniform air after [`predict_from_table`]: the lanes that used the table (`ok`)
/// take its drag rate α C* from `s.f[0]` (the midpoint's slip is the predictor's s, and
/// α C(β s) = α C*), the others [`em_rate`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rate_from_table<T: Real, L: DragLaw<T> + ?Sized, const N: usize, F>(
    law: &L,
    c: &Consts<T>,
    s: &mut Scratch<T, N>,
    n: usize,
    air: F,
    ok: &[bool; N],
    all_ok: bool,
) where
    F: Fn(&Scratch<T, N>, usize) -> AirSample<T>,
{
    let n = n.min(N);
    for i in 0..n {
        let k = s.f[0][i];
        let (e, p1, p2) = phi12_fast(k * c.dt);
        set4(&mut s.f, i, [k, e, p1, p2]);
    }
    // As in `predict_from_table`: a masked law evaluation on every lane would cost what the
    // table saves.
    if !all_ok {
        for i in 0..n {
            if !ok[i] {
                let fi = em_rate(law, c, s.d[i], s.inv_d[i], get(&s.vm, i), &air(s, i));
                set4(&mut s.f, i, fi);
            }
        }
    }
}

/// The exponential midpoint's drag rate and exponential factors ([`em_rate`]) for lanes
/// `0..n` into the scratch; `air(s, i)` is the air at lane `i`'s midpoint. For a law with
/// [`DragLaw::lane_newton`] (a table), through local arrays, as in [`predict`].
#[inline(always)]
fn rate<T: Real, L: DragLaw<T> + ?Sized, const N: usize, F>(
    law: &L,
    c: &Consts<T>,
    s: &mut Scratch<T, N>,
    n: usize,
    air: F,
) where
    F: Fn(&Scratch<T, N>, usize) -> AirSample<T>,
{
    let n = n.min(N);
    if !law.lane_newton() {
        for i in 0..n {
            let f = em_rate(law, c, s.d[i], s.inv_d[i], get(&s.vm, i), &air(s, i));
            set4(&mut s.f, i, f);
        }
        return;
    }
    let mut f = [[T::zero(); N]; 4];
    for i in 0..n {
        let fi = em_rate(law, c, s.d[i], s.inv_d[i], get(&s.vm, i), &air(s, i));
        set4(&mut f, i, fi);
    }
    s.f = f;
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
            return (i + 1, c.unstable(integ.name(), s.d[i]));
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
    (n.min(N), c.unstable(integ.name(), s.d[0]))
}

impl Integrator {
    /// Advances one drop of diameter `d` (m) at position `x` (m) and velocity `v` (m/s) by `dt`
    /// (s) in the air field `air`. A convenience for single drops; a [`crate::Spray`] steps
    /// many drops in parallel with the same arithmetic (bitwise identical results).
    ///
    /// # Errors
    /// [`DropletError::InvalidParameter`] for a bad `d` or `dt`, or a local air density outside
    /// 0 < ρ_a < ρ_p.
    pub fn step<T: Real, A: AirField<T>>(
        &self,
        model: &Model<T>,
        air: &A,
        x: &mut Vector3<T>,
        v: &mut Vector3<T>,
        d: T,
        dt: T,
    ) -> Result<(), DropletError> {
        positive("diameter (m)", to_f64(d))?;
        positive("time step (s)", to_f64(dt))?;
        let c = Consts::new(model, dt);
        let integ = *self;
        let slip = for_step(model, integ, &c);
        let slip = slip.as_deref();
        let mut s = Scratch::<T, 1>::new();
        let (x, v, d) = (
            std::slice::from_mut(x),
            std::slice::from_mut(v),
            std::slice::from_ref(&d),
        );
        dispatch!(model.law(), law => step_slices(integ, law, &c, air, x, v, d, &mut s, &mut (), slip))
    }

    /// [`Integrator::step`] on plain arrays: position `x` (m) and velocity `v` (m/s).
    ///
    /// # Errors
    /// As [`Integrator::step`] (nothing is changed on error).
    pub fn step_arrays<T: Real, A: AirField<T>>(
        &self,
        model: &Model<T>,
        air: &A,
        x: &mut [T; 3],
        v: &mut [T; 3],
        d: T,
        dt: T,
    ) -> Result<(), DropletError> {
        let (mut xv, mut vv) = (Vector3::from(*x), Vector3::from(*v));
        self.step(model, air, &mut xv, &mut vv, d, dt)?;
        *x = xv.into();
        *v = vv.into();
        Ok(())
    }
}
