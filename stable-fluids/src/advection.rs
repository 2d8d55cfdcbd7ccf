//! Advection schemes: Stam's semi-Lagrangian step with trilinear interpolation (Stam 1999),
//! MacCormack (Selle, Fedkiw, Kim, Liu & Rossignac 2008) and BFECC (Kim, Liu, Llamas &
//! Rossignac 2005) with the min/max limiter of Selle et al., and a conservative donor-cell
//! (first-order upwind finite-volume) scalar transport for exact mass accounting.

use rayon::prelude::*;

use crate::grid::{Field, MacVelocity};

/// Which advection scheme moves velocity and (unless [`MassTransport::FluxForm`]) scalars.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdvectionScheme {
    /// Semi-Lagrangian backtrace with trilinear interpolation (Stam 1999): unconditionally
    /// stable, first order at fixed CFL.
    #[default]
    SemiLagrangian,
    /// MacCormack forward–backward correction with a min/max clamp (Selle et al. 2008):
    /// second order in smooth regions, one extra backtrace.
    MacCormack,
    /// MacCormack without the clamp: second order also at extrema, but not bounded (may
    /// overshoot and, for scalars, go negative); for diagnosis.
    MacCormackUnlimited,
    /// Back and forth error compensation and correction (Kim et al. 2005) with the same
    /// clamp: second order, two extra backtraces.
    Bfecc,
}

impl AdvectionScheme {
    /// The default scheme of the velocity (self-advection),
    /// [`FluidConfig::advection`](crate::FluidConfig::advection): chosen by measured error per
    /// cost (issue 16, `docs/stable-fluids.md`, "Advection defaults").
    pub const VELOCITY_DEFAULT: AdvectionScheme = AdvectionScheme::MacCormack;
    /// The default scheme of the transported scalars,
    /// [`FluidConfig::scalar_advection`](crate::FluidConfig::scalar_advection): chosen by
    /// measured error per cost (issue 16).
    pub const SCALAR_DEFAULT: AdvectionScheme = AdvectionScheme::Bfecc;
    /// Every scheme, in order of cost (backtraces per sample: 1, 2, 2, 3).
    pub const ALL: [AdvectionScheme; 4] = [
        AdvectionScheme::SemiLagrangian,
        AdvectionScheme::MacCormack,
        AdvectionScheme::MacCormackUnlimited,
        AdvectionScheme::Bfecc,
    ];
}

/// How the transported scalars account for mass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassTransport {
    /// Advect scalars with the velocity scheme and report the mass change (semi-Lagrangian
    /// advection does not conserve mass).
    #[default]
    Report,
    /// Advect with the velocity scheme, then rescale the vapour field so that the mass after
    /// advection equals the mass before minus the estimated boundary outflow (a documented
    /// global correction: the ledger balances to round-off, local mass errors are smeared).
    GlobalCorrection,
    /// Conservative donor-cell finite-volume fluxes through the MAC faces, sub-stepped so
    /// that the cell CFL sum stays ≤ 0.9: mass changes only by the fluxes through open
    /// boundaries, exact to round-off; first order and diffusive.
    FluxForm,
}

/// An index box `lo ..hi` (exclusive) of samples on which advection is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IndexBox {
    /// Lower corner (inclusive).
    pub lo: [usize; 3],
    /// Upper corner (exclusive).
    pub hi: [usize; 3],
}

impl IndexBox {
    /// The whole of a field with `n` samples per axis.
    pub fn full(n: [usize; 3]) -> Self {
        Self { lo: [0; 3], hi: n }
    }

    /// Number of samples in the box.
    pub fn count(&self) -> usize {
        (0..3)
            .map(|a| self.hi[a].saturating_sub(self.lo[a]))
            .product()
    }
}

/// One semi-Lagrangian pass: `dst(x) = src(x − σ Δt u(x))` for the samples of `dst` inside
/// `region` (`sign` = ±1 selects forward or backward tracing); also writes the min / max of
/// the interpolation stencil into `bounds` if given. `dt_cells` = Δt / h (s m⁻¹).
pub(crate) fn sl_pass(
    src: &Field,
    vel: &MacVelocity,
    dt_cells: f64,
    dst: &mut [f64],
    region: IndexBox,
    rk2: bool,
    mut bounds: Option<(&mut [f64], &mut [f64])>,
) {
    let n = src.n;
    let off = src.offset;
    let slab = n[0] * n[1];
    // samples of a face component sit exactly on faces of the velocity grid
    let face_axis = (0..3).find(|&a| vel.component(a).n == n && vel.component(a).offset == off);
    // cells of the velocity grid along each axis
    let cells = [vel.v.n[0], vel.u.n[1], vel.u.n[2]];
    let has_walls = src.walls.iter().any(Option::is_some);
    let body = |k: usize, out: &mut [f64], lo: Option<&mut [f64]>, hi: Option<&mut [f64]>| {
        if k < region.lo[2] || k >= region.hi[2] {
            return;
        }
        let (mut lo, mut hi) = (lo, hi);
        for j in region.lo[1]..region.hi[1] {
            for i in region.lo[0]..region.hi[0] {
                let s = [i as f64 + off[0], j as f64 + off[1], k as f64 + off[2]];
                let u = match face_axis {
                    Some(a) => {
                        let c = [i, j, k][a];
                        if c >= 1 && c < cells[a] {
                            vel.at_face_interior(a, i, j, k)
                        } else {
                            vel.at_face(a, i, j, k)
                        }
                    }
                    None => vel.sample_cells(s),
                };
                let u = if rk2 {
                    // midpoint rule for the characteristic (Stam 1999 traces with RK2)
                    let m = [
                        s[0] - 0.5 * dt_cells * u[0],
                        s[1] - 0.5 * dt_cells * u[1],
                        s[2] - 0.5 * dt_cells * u[2],
                    ];
                    vel.sample_cells(m)
                } else {
                    u
                };
                let d = [
                    s[0] - dt_cells * u[0],
                    s[1] - dt_cells * u[1],
                    s[2] - dt_cells * u[2],
                ];
                let l = i + n[0] * j;
                if let (Some(lo), Some(hi)) = (lo.as_deref_mut(), hi.as_deref_mut()) {
                    let (v, a, b) = src.sample_cells_bounds(d);
                    if has_walls {
                        let (v, wa, wb) = src.apply_walls(d, v);
                        out[l] = v;
                        lo[l] = a.min(wa);
                        hi[l] = b.max(wb);
                    } else {
                        out[l] = v;
                        lo[l] = a;
                        hi[l] = b;
                    }
                } else if has_walls {
                    out[l] = src.apply_walls(d, src.sample_cells(d)).0;
                } else {
                    out[l] = src.sample_cells(d);
                }
            }
        }
    };
    match bounds.take() {
        Some((lo, hi)) => {
            dst.par_chunks_mut(slab)
                .zip(lo.par_chunks_mut(slab).zip(hi.par_chunks_mut(slab)))
                .enumerate()
                .for_each(|(k, (o, (l, h)))| body(k, o, Some(l), Some(h)));
        }
        None => {
            dst.par_chunks_mut(slab)
                .enumerate()
                .for_each(|(k, o)| body(k, o, None, None));
        }
    }
}

/// Advect `field` through `vel` over `dt` (s) with `scheme`, on the samples in `region`
/// (other samples are left unchanged). `h` is the cell size (m); `rk2` traces the
/// characteristic with the midpoint rule instead of one Euler step.
pub fn advect_field(
    field: &mut Field,
    vel: &MacVelocity,
    dt: f64,
    h: f64,
    scheme: AdvectionScheme,
    region: IndexBox,
    rk2: bool,
) {
    advect_field_with(field, vel, dt, h, scheme, region, rk2, &mut Vec::new());
}

/// [`advect_field`] reusing `scratch` (any content; left holding the old values) so that a
/// stepping loop does not allocate and page-fault a fresh array every step.
#[allow(clippy::too_many_arguments)]
pub fn advect_field_with(
    field: &mut Field,
    vel: &MacVelocity,
    dt: f64,
    h: f64,
    scheme: AdvectionScheme,
    region: IndexBox,
    rk2: bool,
    scratch: &mut Vec<f64>,
) {
    let mut b = AdvectionBuffers {
        out: std::mem::take(scratch),
        ..Default::default()
    };
    advect_field_buffered(field, vel, dt, h, scheme, region, rk2, &mut b);
    *scratch = b.out;
}

/// The work arrays of [`advect_field_buffered`], kept between calls so that the two- and
/// three-pass schemes (MacCormack, BFECC) allocate nothing per step.
#[derive(Debug, Clone, Default)]
pub struct AdvectionBuffers {
    out: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    back: Vec<f64>,
    fwd: Option<Field>,
    corr: Option<Field>,
    /// The old values of the donor-cell step ([`MassTransport::FluxForm`]).
    donor: [Vec<f64>; 3],
}

impl AdvectionBuffers {
    /// The donor-cell step's buffer of old values.
    pub(crate) fn donor(&mut self) -> &mut [Vec<f64>; 3] {
        &mut self.donor
    }
}

/// A field shaped like `like` in `slot` (reused when the shape matches), its data equal to
/// `like`'s if `copy`.
fn shaped<'a>(slot: &'a mut Option<Field>, like: &Field, copy: bool) -> &'a mut Field {
    match slot {
        Some(f) if f.n == like.n && f.data.len() == like.data.len() => {
            f.offset = like.offset;
            f.axes = like.axes;
            f.walls = like.walls;
            if copy {
                f.data.copy_from_slice(&like.data);
            }
        }
        _ => *slot = Some(like.clone()),
    }
    slot.as_mut().expect("set above")
}

/// [`advect_field`] with reusable work arrays: the same arithmetic, bit-identical results.
#[allow(clippy::too_many_arguments)]
pub fn advect_field_buffered(
    field: &mut Field,
    vel: &MacVelocity,
    dt: f64,
    h: f64,
    scheme: AdvectionScheme,
    region: IndexBox,
    rk2: bool,
    buf: &mut AdvectionBuffers,
) {
    if region.count() == 0 {
        return;
    }
    let dtc = dt / h;
    let len = field.data.len();
    let full = region == IndexBox::full(field.n);
    let AdvectionBuffers {
        out,
        lo,
        hi,
        back,
        fwd,
        corr,
        ..
    } = buf;
    match scheme {
        AdvectionScheme::SemiLagrangian => {
            out.resize(len, 0.0);
            if !full {
                out.copy_from_slice(&field.data);
            }
            sl_pass(field, vel, dtc, out, region, rk2, None);
            std::mem::swap(&mut field.data, out);
        }
        AdvectionScheme::MacCormack | AdvectionScheme::MacCormackUnlimited => {
            let limit = scheme == AdvectionScheme::MacCormack;
            lo.resize(len, 0.0);
            hi.resize(len, 0.0);
            back.resize(len, 0.0);
            // outside `region` the forward field must hold the old values (the backward
            // trace may sample there)
            let fwd = shaped(fwd, field, !full);
            sl_pass(field, vel, dtc, &mut fwd.data, region, rk2, Some((lo, hi)));
            sl_pass(fwd, vel, -dtc, back, region, rk2, None);
            combine(field, out, region, |l, src| {
                let v = fwd.data[l] + 0.5 * (src[l] - back[l]);
                if limit { v.clamp(lo[l], hi[l]) } else { v }
            });
        }
        AdvectionScheme::Bfecc => {
            lo.resize(len, 0.0);
            hi.resize(len, 0.0);
            back.resize(len, 0.0);
            let fwd = shaped(fwd, field, !full);
            sl_pass(field, vel, dtc, &mut fwd.data, region, rk2, Some((lo, hi)));
            if !full {
                back.copy_from_slice(&field.data);
            }
            sl_pass(fwd, vel, -dtc, back, region, rk2, None);
            let corr = shaped(corr, field, false);
            corr.data
                .par_iter_mut()
                .zip(back.par_iter())
                .zip(field.data.par_iter())
                .for_each(|((c, b), s)| {
                    *c = s + 0.5 * (s - b);
                });
            // the corrected pass writes into `back` (no longer needed)
            if !full {
                back.copy_from_slice(&field.data);
            }
            sl_pass(corr, vel, dtc, back, region, rk2, None);
            combine(field, out, region, |l, src| {
                if lo[l] > hi[l] {
                    src[l]
                } else {
                    back[l].clamp(lo[l], hi[l])
                }
            });
        }
    }
}

/// `field.data[l] = g(l, old data)` for the samples inside `region` (the rest unchanged),
/// through the buffer `out`.
fn combine<G>(field: &mut Field, out: &mut Vec<f64>, region: IndexBox, g: G)
where
    G: Fn(usize, &[f64]) -> f64 + Sync,
{
    let n = field.n;
    let slab = n[0] * n[1];
    out.resize(field.data.len(), 0.0);
    let src = &field.data;
    let full = region == IndexBox::full(n);
    out.par_chunks_mut(slab).enumerate().for_each(|(k, o)| {
        let base = k * slab;
        if full {
            for (l, v) in o.iter_mut().enumerate() {
                *v = g(base + l, src);
            }
            return;
        }
        for j in 0..n[1] {
            for i in 0..n[0] {
                let l = i + n[0] * j;
                let inside = (region.lo[0]..region.hi[0]).contains(&i)
                    && (region.lo[1]..region.hi[1]).contains(&j)
                    && (region.lo[2]..region.hi[2]).contains(&k);
                o[l] = if inside {
                    g(base + l, src)
                } else {
                    src[base + l]
                };
            }
        }
    });
    std::mem::swap(&mut field.data, out);
}

/// One conservative donor-cell step of `∂ψ/∂t + ∇·(u ψ) = 0` for `N` cell-centred
/// perturbations `psis` (background 0 outside the domain: inflow brings ψ = 0) through the
/// same velocity, on cells inside `region`, in one sweep (the face velocities are loaded once
/// for all fields; each field's arithmetic is that of a step of its own). Returns for each
/// field the amount `Σ_boundary u_n ψ_upwind h² Δt` carried out through non-periodic domain
/// faces (unit of ψ times m³); the update is exactly conservative: each face flux is computed
/// identically for both of its cells. `scratch` holds the old values (reused, no allocation
/// per call).
pub(crate) fn donor_cell_step<const N: usize>(
    psis: [&mut Field; N],
    vel: &MacVelocity,
    dt: f64,
    h: f64,
    periodic: [bool; 3],
    region: IndexBox,
    scratch: &mut [Vec<f64>; N],
) -> [f64; N] {
    let n = psis[0].n;
    let [nx, ny, nz] = n;
    let slab = nx * ny;
    for (buf, psi) in scratch.iter_mut().zip(&psis) {
        debug_assert_eq!(psi.n, n);
        buf.clear();
        buf.extend_from_slice(&psi.data);
    }
    let srcs: [&[f64]; N] = std::array::from_fn(|q| scratch[q].as_slice());
    let c = dt / h;
    // Value of ψ in cell (i,j,k) with i possibly −1 or n (ghost): wrap or 0.
    let get = |src: &[f64], ci: isize, cj: isize, ck: isize| -> f64 {
        let w = |v: isize, m: usize, p: bool| -> Option<usize> {
            if v >= 0 && (v as usize) < m {
                Some(v as usize)
            } else if p {
                Some(v.rem_euclid(m as isize) as usize)
            } else {
                None
            }
        };
        match (
            w(ci, nx, periodic[0]),
            w(cj, ny, periodic[1]),
            w(ck, nz, periodic[2]),
        ) {
            (Some(a), Some(b), Some(d)) => src[a + nx * (b + ny * d)],
            _ => 0.0,
        }
    };
    let flux = |u: f64, left: f64, right: f64| if u > 0.0 { u * left } else { u * right };
    let (ud, vd, wd) = (&vel.u.data, &vel.v.data, &vel.w.data);
    // strides of the face arrays: u has nx + 1 faces per row, v ny + 1 rows per slab
    let (usx, vslab) = (nx + 1, nx * (ny + 1));
    let slab_body = |k: usize, outs: [&mut [f64]; N]| -> [f64; N] {
        let mut lost = [0.0; N];
        if k < region.lo[2] || k >= region.hi[2] {
            return lost;
        }
        let k_inner = k >= 1 && k + 1 < nz;
        for j in region.lo[1]..region.hi[1] {
            let jk_inner = k_inner && j >= 1 && j + 1 < ny;
            for i in region.lo[0]..region.hi[0] {
                let (ii, jj, kk) = (i as isize, j as isize, k as isize);
                let idx = i + nx * (j + ny * k);
                let inner = jk_inner && i >= 1 && i + 1 < nx;
                let fu = i + usx * (j + ny * k);
                let fv = i + nx * j + vslab * k;
                let (uxm, uxp) = (ud[fu], ud[fu + 1]);
                let (vym, vyp) = (vd[fv], vd[fv + nx]);
                let (wzm, wzp) = (wd[idx], wd[idx + slab]);
                for q in 0..N {
                    let src = srcs[q];
                    let me = src[idx];
                    // the six neighbours: direct loads inside the box (the values the
                    // ghost-aware `get` returns there), `get` on the box's edges
                    let [xm, xp, ym, yp, zm, zp] = if inner {
                        [
                            src[idx - 1],
                            src[idx + 1],
                            src[idx - nx],
                            src[idx + nx],
                            src[idx - slab],
                            src[idx + slab],
                        ]
                    } else {
                        [
                            get(src, ii - 1, jj, kk),
                            get(src, ii + 1, jj, kk),
                            get(src, ii, jj - 1, kk),
                            get(src, ii, jj + 1, kk),
                            get(src, ii, jj, kk - 1),
                            get(src, ii, jj, kk + 1),
                        ]
                    };
                    let fxm = flux(uxm, xm, me);
                    let fxp = flux(uxp, me, xp);
                    let fym = flux(vym, ym, me);
                    let fyp = flux(vyp, me, yp);
                    let fzm = flux(wzm, zm, me);
                    let fzp = flux(wzp, me, zp);
                    outs[q][i + nx * j] = me - c * ((fxp - fxm) + (fyp - fym) + (fzp - fzm));
                    if inner {
                        continue;
                    }
                    let lost = &mut lost[q];
                    if !periodic[0] {
                        if i == 0 {
                            *lost -= fxm;
                        }
                        if i + 1 == nx {
                            *lost += fxp;
                        }
                    }
                    if !periodic[1] {
                        if j == 0 {
                            *lost -= fym;
                        }
                        if j + 1 == ny {
                            *lost += fyp;
                        }
                    }
                    if !periodic[2] {
                        if k == 0 {
                            *lost -= fzm;
                        }
                        if k + 1 == nz {
                            *lost += fzp;
                        }
                    }
                }
            }
        }
        lost
    };
    // per-slab partial sums added in slab order: independent of the thread count
    let mut chunks: Vec<[&mut [f64]; N]> = Vec::with_capacity(nz);
    {
        let mut iters: [_; N] = psis.map(|p| p.data.chunks_mut(slab));
        for _ in 0..nz {
            chunks.push(std::array::from_fn(|q| {
                iters[q].next().expect("one chunk per slab")
            }));
        }
    }
    let mut parts = Vec::new();
    chunks
        .into_par_iter()
        .enumerate()
        .map(|(k, outs)| slab_body(k, outs))
        .collect_into_vec(&mut parts);
    let mut outflow = [0.0; N];
    for q in 0..N {
        let s: f64 = parts.iter().map(|p| p[q]).sum();
        outflow[q] = s * h * h * dt;
    }
    outflow
}

/// Explicit forward-Euler advection with central differences, `ψ ← ψ − Δt u·∇ψ`, on a
/// cell-centred field: **unconditionally unstable** for pure advection (von Neumann
/// amplification factor `|1 + i·CFL·sin(kh)| > 1`), provided only to show in the tests what
/// the semi-Lagrangian step protects against.
pub fn forward_euler_central(psi: &mut Field, vel: &MacVelocity, dt: f64, h: f64) {
    let n = psi.n;
    let src = psi.clone();
    let slab = n[0] * n[1];
    psi.data
        .par_chunks_mut(slab)
        .enumerate()
        .for_each(|(k, out)| {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let s = [i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5];
                    let u = vel.sample_cells(s);
                    let mut g = 0.0;
                    for a in 0..3 {
                        if n[a] == 1 {
                            continue;
                        }
                        let mut sp = s;
                        let mut sm = s;
                        sp[a] += 1.0;
                        sm[a] -= 1.0;
                        g += u[a] * (src.sample_cells(sp) - src.sample_cells(sm)) / (2.0 * h);
                    }
                    out[i + n[0] * j] = src.data[i + n[0] * (j + n[1] * k)] - dt * g;
                }
            }
        });
}
