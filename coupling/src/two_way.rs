//! Two-way momentum exchange between drop parcels and the cloud's air (issue 12, item 1).
//!
//! The paper couples one way: drops feel the air (Eqs. 11–13) but never push it. Here each
//! parcel's drag impulse goes back to the staggered (MAC) air grid with the very trilinear
//! weights the parcel samples the air with, so drops + air conserve momentum to round-off.
//!
//! ## The scheme (a cell-implicit predictor, then exact impulses)
//! Let parcel i carry mass `m_i = weight·ρ_w π D³/6` (kg), velocity `v_i` (m/s), drag rate
//! `k_i = 1/τ_i` (1/s, the drag law's `k(|w|)` at the start of the step) and buoyancy-reduced
//! gravity `g′_i = (1 − ρ_a/ρ_w) g` (m/s²); `w_if` its trilinear weight on face f of one
//! velocity component, `M_f = ρ_a V_f` the air mass of the face's control volume (kg).
//! Coupled implicit Euler for one parcel in one face volume,
//! `m(v′ − v) = m k Δt (u′ − v′) + m g′ Δt`, `M(u′ − u) = −m k Δt (u′ − v′)`, has the air
//! solution `u′ = (M u + m β (v + g′Δt)) / (M + m β)` with `β = kΔt/(1 + kΔt)`. Summing the
//! parcels' contributions with their weights (row-sum lumping of the face system) gives the
//! predictor on every face
//!
//! `u*_f = (M_f u_f + Σ_i w_if m_i β_i (v_i + g′_{i,a} Δt)) / (M_f + Σ_i w_if m_i β_i)`,
//!
//! The drops are then stepped (drag-implicit Euler, same k_i) in the air
//! `u*(x_i) = Σ_f w_if u*_f` and the air takes `u*` ([`Exchange::finish`]). That returns every
//! parcel's impulse exactly: its share on face f is `w_if m_i β_i (v_i + g′Δt − u*_f)`, which
//! sums over f to `−m_i(Δv_i − g′_iΔt)`, and over i to `M_f(u*_f − u_f)`; so
//! `Σ_f M_f Δu_f + Σ_i m_i Δv_i = Σ_i m_i g′_i Δt` to round-off, and every face moves to a
//! convex combination of its old value and the parcels' targets: unconditionally stable.
//!
//! **Changed from the sketch, and why.** Returning the impulses with a face-independent
//! share, `Δu_f = −Σ_i w_if m_i(Δv_i − g′Δt)/M_f`, is also exact in momentum, but it differs from
//! `u*` by `Σ_i w_if m_i β_i (u*_f − u*(x_i))/M_f`: φ times the interpolation defect of u*. At
//! φ = 1000 with scattered parcels that amplified the kinetic energy 14-fold before it decayed
//! (measured in the stability test's first version). Conjugate gradients on the full coupled
//! face system `(M + Σ m β WᵀW) u = …` cure it only when converged (30 iterations per
//! component: energy ratio 0.91; 3 or 10 iterations: ×3·10⁶ and ×4.2) because the leftover
//! residual is again multiplied by φ. The face-wise share above needs no solve. Drops stepped
//! by another integrator get the difference to the linear step back by [`Exchange::correct`].
//! Faces the solver holds fixed (walls, solids) act as infinite mass: `u*_f = u_f`, and their
//! shares are summed as the momentum given to the walls ([`Exchange::wall_momentum`]).
//!
//! The uniform-suspension slip then decays as `s_{n+1} = s_n / (1 + k(1 + φ)Δt)`, implicit
//! Euler of the two-way rate `k(1 + φ)` with `φ = Σm/M` the mass loading (Crowe, Schwarzkopf,
//! Sommerfeld & Tsuji 2012, *Multiphase Flows with Droplets and Particles*, 2nd ed., §4.3:
//! the momentum-coupling parameter). Tested below: round-off momentum, the rate and first-order
//! convergence to `exp(−k(1+φ)t)`, stability at φ = 1000, Δt = 100 τ.
//!
//! The face control volume of a MAC face is `h³`, halved on the domain's boundary faces along
//! the component's own axis (half of its dual cell lies outside), so a uniform lattice of
//! parcels gives a uniform loading.
//!
//! Cost: the 24 weights of each parcel computed once per step (in the predictor, kept for the
//! wall shares and the correction), passes over them, and a copy of the face arrays (`u*`
//! starts as the air); see docs/cloud.md.

use nalgebra::Vector3;
use waterfall_stable_fluids::GridSpec;

/// Where the three staggered components sit: the layout of `waterfall-stable-fluids`'
/// `MacVelocity` (x-fastest, `u` on x-faces with `nx+1` samples along x, offsets ½ on the other
/// axes), for non-periodic axes (the cloud grid of the scene has none).
#[derive(Debug, Clone, PartialEq)]
pub struct FaceLayout {
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Cell edge h (m).
    pub h: f64,
    /// Lower corner of the grid (m).
    pub origin: Vector3<f64>,
}

/// Trilinear weights of one point on one component: 8 (sample index, weight) pairs, sum 1.
pub type Weights = [(usize, f64); 8];

impl FaceLayout {
    /// The layout of a stable-fluids grid.
    pub fn of(grid: &GridSpec) -> Self {
        Self {
            dims: grid.dims,
            h: grid.cell_size,
            origin: grid.origin,
        }
    }

    /// Samples of component `a` along x, y, z.
    pub fn n(&self, a: usize) -> [usize; 3] {
        let mut n = self.dims;
        n[a] += 1;
        n
    }

    /// Number of samples of component `a`.
    pub fn len(&self, a: usize) -> usize {
        let n = self.n(a);
        n[0] * n[1] * n[2]
    }

    /// Zero arrays for the three components.
    pub fn zeros(&self) -> [Vec<f64>; 3] {
        [0, 1, 2].map(|a| vec![0.0; self.len(a)])
    }

    /// Weights of `x` (m) on component `a`: the same clamped trilinear weights as
    /// `Field::sample_cells` of stable-fluids (so sampling and splatting agree).
    #[inline]
    pub fn weights(&self, a: usize, x: &Vector3<f64>) -> Weights {
        let n = self.n(a);
        let mut l = [(0usize, 0usize, 0.0f64); 3];
        for (b, lb) in l.iter_mut().enumerate() {
            let off = if b == a { 0.0 } else { 0.5 };
            let s = (x[b] - self.origin[b]) / self.h - off;
            *lb = if n[b] == 1 {
                (0, 0, 0.0)
            } else {
                let hi = (n[b] - 1) as f64;
                let c = if s > 0.0 { s.min(hi) } else { 0.0 };
                let i0 = (c as usize).min(n[b] - 2);
                (i0, i0 + 1, c - i0 as f64)
            };
        }
        let mut w = [(0usize, 0.0f64); 8];
        for (c, wc) in w.iter_mut().enumerate() {
            let pick = |b: usize| {
                if c >> b & 1 == 0 {
                    (l[b].0, 1.0 - l[b].2)
                } else {
                    (l[b].1, l[b].2)
                }
            };
            let (i, wi) = pick(0);
            let (j, wj) = pick(1);
            let (k, wk) = pick(2);
            *wc = (i + n[0] * (j + n[1] * k), wi * wj * wk);
        }
        w
    }

    /// Value of component data `d` interpolated at `x` (m).
    #[inline]
    pub fn sample(&self, a: usize, d: &[f64], x: &Vector3<f64>) -> f64 {
        self.weights(a, x).iter().map(|&(i, w)| w * d[i]).sum()
    }

    /// Control volume of every face (m³): `h³`, halved on the boundary faces along the
    /// component's own axis.
    pub fn face_volumes(&self) -> [Vec<f64>; 3] {
        let v = self.h.powi(3);
        [0, 1, 2].map(|a| {
            let n = self.n(a);
            let mut out = vec![v; self.len(a)];
            for (idx, o) in out.iter_mut().enumerate() {
                let c = [idx % n[0], (idx / n[0]) % n[1], idx / (n[0] * n[1])];
                if c[a] == 0 || c[a] == self.dims[a] {
                    *o = 0.5 * v;
                }
            }
            out
        })
    }
}

/// One parcel's state at the start of the step, as the exchange needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParcelState {
    /// Position where the parcel samples the air this step (m).
    pub position: Vector3<f64>,
    /// Velocity at the start of the step (m/s).
    pub velocity: Vector3<f64>,
    /// Parcel mass, real-drop count × single-drop mass (kg).
    pub mass: f64,
    /// Drag rate k = 1/τ at the start of the step (1/s, ≥ 0).
    pub rate: f64,
    /// Gravity minus buoyancy per unit mass g′ (m/s²).
    pub gravity: Vector3<f64>,
}

impl ParcelState {
    /// The parcel's weight in the coupled implicit-Euler step, m β with β = kΔt/(1 + kΔt)
    /// (kg): how strongly it pulls a face toward its own velocity over `dt` (s). Used by the
    /// predictor and by the finish, so both see the same share.
    fn implicit_share(&self, dt: f64) -> f64 {
        let kdt = self.rate * dt;
        self.mass * kdt / (1.0 + kdt)
    }
}

/// The drop–air exchange on one grid: face air masses, fixed faces, scratch arrays.
#[derive(Debug, Clone)]
pub struct Exchange {
    layout: FaceLayout,
    volume: [Vec<f64>; 3],
    fixed: [Vec<bool>; 3],
    load: [Vec<f64>; 3],
    star: [Vec<f64>; 3],
    touched: [Vec<usize>; 3],
    wall: Vector3<f64>,
    /// The parcels' weights on the three components, computed once per step by
    /// [`Exchange::predict`] and reused by [`Exchange::finish`] and [`Exchange::correct`]
    /// for a parcel at the same position (bit-identical to computing them again).
    cache: Vec<(Vector3<f64>, [Weights; 3])>,
}

impl Exchange {
    /// An exchange on `layout`; `fixed[a][f]` marks faces the air solver holds fixed.
    pub fn new(layout: FaceLayout, fixed: [Vec<bool>; 3]) -> Self {
        let volume = layout.face_volumes();
        let load = layout.zeros();
        let star = layout.zeros();
        Self {
            layout,
            volume,
            fixed,
            load,
            star,
            touched: [vec![], vec![], vec![]],
            wall: Vector3::zeros(),
            cache: Vec::new(),
        }
    }

    /// The layout.
    pub fn layout(&self) -> &FaceLayout {
        &self.layout
    }

    /// Face control volumes (m³).
    pub fn volumes(&self) -> &[Vec<f64>; 3] {
        &self.volume
    }

    /// Air momentum `Σ_f ρ V_f u_f` (kg m/s) of face data `air` at density `rho` (kg/m³).
    pub fn air_momentum(&self, air: [&[f64]; 3], rho: f64) -> Vector3<f64> {
        Vector3::from_fn(|a, _| {
            air[a]
                .iter()
                .zip(&self.volume[a])
                .map(|(u, v)| rho * v * u)
                .sum()
        })
    }

    /// Momentum the fixed faces (walls, solids) took in the last [`Exchange::finish`] (kg m/s).
    pub fn wall_momentum(&self) -> Vector3<f64> {
        self.wall
    }

    /// The cell-implicit predictor `u*` on every face from the air `air` (m/s) of density
    /// `rho` (kg/m³) and the parcels, for a step `dt` (s); only faces the parcels touch are
    /// visited (cost O(24 × parcels)). Fixed faces keep their value.
    pub fn predict(
        &mut self,
        air: [&[f64]; 3],
        rho: f64,
        parcels: &[ParcelState],
        dt: f64,
    ) -> &[Vec<f64>; 3] {
        for a in 0..3 {
            for &f in &self.touched[a] {
                self.load[a][f] = 0.0;
                self.star[a][f] = 0.0;
            }
            self.touched[a].clear();
        }
        for a in 0..3 {
            self.star[a].copy_from_slice(air[a]);
        }
        let layout = &self.layout;
        self.cache.clear();
        self.cache.extend(parcels.iter().map(|p| {
            (
                p.position,
                [0, 1, 2].map(|a| layout.weights(a, &p.position)),
            )
        }));
        // accumulate Σ w m β and Σ w m β (v + g′Δt); `star` holds u until first touched
        for (p, (_, ws)) in parcels.iter().zip(&self.cache) {
            let mb = p.implicit_share(dt);
            if mb == 0.0 {
                continue;
            }
            for (a, wa) in ws.iter().enumerate() {
                let target = p.velocity[a] + p.gravity[a] * dt;
                for &(f, w) in wa {
                    if w == 0.0 || self.fixed[a][f] {
                        continue;
                    }
                    if self.load[a][f] == 0.0 {
                        self.touched[a].push(f);
                        self.star[a][f] = rho * self.volume[a][f] * air[a][f];
                    }
                    self.load[a][f] += w * mb;
                    self.star[a][f] += w * mb * target;
                }
            }
        }
        for a in 0..3 {
            for &f in &self.touched[a] {
                self.star[a][f] /= rho * self.volume[a][f] + self.load[a][f];
            }
        }
        &self.star
    }

    /// The predicted air velocity u* (m/s) at `x` (m), after [`Exchange::predict`].
    pub fn sample_star(&self, x: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|a, _| self.layout.sample(a, &self.star[a], x))
    }

    /// The weights of parcel `i` (at `x`) on the three components: those
    /// [`Exchange::predict`] kept when it saw the parcel at the same position, else computed.
    #[inline]
    fn parcel_weights(&self, i: usize, x: &Vector3<f64>) -> [Weights; 3] {
        match self.cache.get(i) {
            Some((y, w)) if y == x => *w,
            _ => [0, 1, 2].map(|a| self.layout.weights(a, x)),
        }
    }

    /// Finish the step: the air takes `u*` on every face the parcels touched. When each drop
    /// was stepped by [`implicit_drop_velocity`] in `u*` with the rate of its [`ParcelState`],
    /// this returns every parcel's impulse exactly: the face-f share of parcel i,
    /// `w_if m_i β_i (v_i + g′Δt − u*_f)`, sums over f to `−m_i(Δv_i − g′Δt)` (Σ_f w_if = 1),
    /// and summed over i it is `M_f (u*_f − u_f)` by the predictor's definition — drops + air
    /// conserve momentum to round-off, and each face moves to a convex combination of its old
    /// value and the parcels' targets (unconditionally stable, no overshoot at any loading).
    /// The shares of fixed faces are summed into [`Exchange::wall_momentum`].
    pub fn finish(&mut self, air: [&mut [f64]; 3], parcels: &[ParcelState], dt: f64) {
        self.wall = Vector3::zeros();
        for (a, comp) in air.into_iter().enumerate() {
            for &f in &self.touched[a] {
                comp[f] = self.star[a][f];
            }
        }
        for (i, p) in parcels.iter().enumerate() {
            let mb = p.implicit_share(dt);
            if mb == 0.0 {
                continue;
            }
            let ws = self.parcel_weights(i, &p.position);
            for (a, wa) in ws.iter().enumerate() {
                let target = p.velocity[a] + p.gravity[a] * dt;
                for &(f, w) in wa {
                    if w != 0.0 && self.fixed[a][f] {
                        self.wall[a] += w * mb * (target - self.star[a][f]);
                    }
                }
            }
        }
    }

    /// For drops stepped by another integrator (nonlinear drag): return the part of their
    /// impulse the linear step of [`Exchange::finish`] did not, `−m_i(v_i′ − v_i^lin)`, splatted
    /// with the trilinear weights (exact momentum; small when the drag rate changes little
    /// over the step). Shares of fixed faces go to [`Exchange::wall_momentum`].
    pub fn correct(
        &mut self,
        air: [&mut [f64]; 3],
        rho: f64,
        parcels: &[ParcelState],
        new_velocity: &[Vector3<f64>],
        dt: f64,
    ) {
        let mut air = air;
        for (i, (p, v1)) in parcels.iter().zip(new_velocity).enumerate() {
            let ws = self.parcel_weights(i, &p.position);
            // u* at the parcel: `sample_star` with the kept weights (the same sums)
            let star = Vector3::from_fn(|a, _| {
                ws[a].iter().map(|&(f, w)| w * self.star[a][f]).sum::<f64>()
            });
            let lin = implicit_drop_velocity(p, &star, dt);
            let j = (v1 - lin) * p.mass;
            for (a, comp) in air.iter_mut().enumerate() {
                if j[a] == 0.0 {
                    continue;
                }
                for &(f, w) in &ws[a] {
                    if self.fixed[a][f] {
                        self.wall[a] -= w * j[a];
                    } else {
                        comp[f] -= w * j[a] / (rho * self.volume[a][f]);
                    }
                }
            }
        }
    }
}

/// Drag-implicit Euler for a linear (frozen-rate) drag in air `u` (m/s):
/// `v′ = (v + g′Δt + kΔt u)/(1 + kΔt)` — the drop half of the coupled implicit step.
pub fn implicit_drop_velocity(p: &ParcelState, u: &Vector3<f64>, dt: f64) -> Vector3<f64> {
    let kdt = p.rate * dt;
    (p.velocity + p.gravity * dt + u * kdt) / (1.0 + kdt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use waterfall_stable_fluids::{FluidConfig, StableFluids};

    fn layout(n: usize) -> FaceLayout {
        FaceLayout {
            dims: [n, n, n],
            h: 1.0 / n as f64,
            origin: Vector3::zeros(),
        }
    }

    fn no_fixed(l: &FaceLayout) -> [Vec<bool>; 3] {
        [0, 1, 2].map(|a| vec![false; l.len(a)])
    }

    /// A small deterministic generator (xorshift) for positions.
    fn rng(s: &mut u64) -> f64 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn weights_sample_like_stable_fluids() {
        let g = GridSpec::new([5, 4, 3], 0.7, Vector3::new(-1.0, 0.5, 2.0)).unwrap();
        let mut f = StableFluids::new(FluidConfig::new(g.clone())).unwrap();
        f.set_velocity_fn(|x| Vector3::new(x.y * x.z, x.x - x.z * x.z, x.x * x.y + 1.0));
        let l = FaceLayout::of(&g);
        let vel = f.velocity();
        let mut s = 7u64;
        for _ in 0..200 {
            let x = Vector3::new(
                -1.2 + 4.0 * rng(&mut s),
                0.3 + 3.2 * rng(&mut s),
                1.8 + 2.5 * rng(&mut s),
            );
            let want = f.sample_velocity(&x);
            for a in 0..3 {
                let got = l.sample(a, &vel.component(a).data, &x);
                let ws: f64 = l.weights(a, &x).iter().map(|p| p.1).sum();
                assert!((ws - 1.0).abs() < 1e-14);
                assert!((got - want[a]).abs() < 1e-12 * (1.0 + want[a].abs()), "{a}");
            }
        }
    }

    /// Random parcels and air in a box with every face free, no gravity.
    fn random_box(
        n: usize,
        parcels: usize,
        phi: f64,
        seed: u64,
    ) -> (Exchange, [Vec<f64>; 3], Vec<ParcelState>) {
        let l = layout(n);
        let ex = Exchange::new(l.clone(), no_fixed(&l));
        let mut s = seed;
        let air = [0, 1, 2].map(|a| (0..l.len(a)).map(|_| rng(&mut s) - 0.5).collect());
        let m = phi * 1.2 / parcels as f64; // total drop mass = φ × air mass (1 m³, 1.2 kg/m³)
        let ps = (0..parcels)
            .map(|_| ParcelState {
                position: Vector3::new(rng(&mut s), rng(&mut s), rng(&mut s)),
                velocity: Vector3::new(rng(&mut s), rng(&mut s), rng(&mut s)) * 4.0,
                mass: m * (0.5 + rng(&mut s)),
                rate: 10.0 + 100.0 * rng(&mut s),
                gravity: Vector3::zeros(),
            })
            .collect();
        (ex, air, ps)
    }

    fn step(ex: &mut Exchange, air: &mut [Vec<f64>; 3], ps: &mut [ParcelState], dt: f64) {
        step_moving(ex, air, ps, dt, true);
    }

    fn step_moving(
        ex: &mut Exchange,
        air: &mut [Vec<f64>; 3],
        ps: &mut [ParcelState],
        dt: f64,
        moving: bool,
    ) {
        ex.predict([&air[0], &air[1], &air[2]], 1.2, ps, dt);
        let v1: Vec<_> = ps
            .iter()
            .map(|p| implicit_drop_velocity(p, &ex.sample_star(&p.position), dt))
            .collect();
        let [a0, a1, a2] = air;
        ex.finish([a0, a1, a2], ps, dt);
        for (p, v) in ps.iter_mut().zip(v1) {
            p.velocity = v;
            if moving {
                p.position += v * dt;
            }
            p.position = p.position.map(|c| c.rem_euclid(1.0));
        }
    }

    fn total(ex: &Exchange, air: &[Vec<f64>; 3], ps: &[ParcelState]) -> Vector3<f64> {
        ex.air_momentum([&air[0], &air[1], &air[2]], 1.2)
            + ps.iter().map(|p| p.velocity * p.mass).sum::<Vector3<f64>>()
    }

    #[test]
    fn closed_box_conserves_momentum_to_round_off() {
        for phi in [0.1, 10.0, 1000.0] {
            let (mut ex, mut air, mut ps) = random_box(6, 300, phi, 99);
            let p0 = total(&ex, &air, &ps);
            let scale = ps.iter().map(|p| p.velocity.norm() * p.mass).sum::<f64>() + 1.2;
            for _ in 0..40 {
                step(&mut ex, &mut air, &mut ps, 0.04);
            }
            let err = (total(&ex, &air, &ps) - p0).norm() / scale;
            assert!(err < 1e-13, "phi {phi}: relative momentum error {err:e}");
        }
    }

    #[test]
    fn another_integrator_is_corrected_exactly() {
        let (mut ex, mut air, mut ps) = random_box(5, 200, 50.0, 3);
        let p0 = total(&ex, &air, &ps);
        let dt = 0.04;
        for _ in 0..20 {
            ex.predict([&air[0], &air[1], &air[2]], 1.2, &ps, dt);
            // an exponential (frozen-rate) step instead of implicit Euler
            let v1: Vec<_> = ps
                .iter()
                .map(|p| {
                    let u = ex.sample_star(&p.position);
                    u + (p.velocity - u) * (-p.rate * dt).exp()
                })
                .collect();
            let [a0, a1, a2] = &mut air;
            ex.finish([&mut *a0, &mut *a1, &mut *a2], &ps, dt);
            ex.correct([a0, a1, a2], 1.2, &ps, &v1, dt);
            for (p, v) in ps.iter_mut().zip(v1) {
                p.velocity = v;
            }
        }
        let scale = ps.iter().map(|p| p.velocity.norm() * p.mass).sum::<f64>() + 1.2;
        assert!((total(&ex, &air, &ps) - p0).norm() / scale < 1e-13);
    }

    /// One parcel at every cell centre: uniform loading φ on every face.
    fn suspension(
        n: usize,
        phi: f64,
        k: f64,
        slip: f64,
    ) -> (Exchange, [Vec<f64>; 3], Vec<ParcelState>) {
        let l = layout(n);
        let ex = Exchange::new(l.clone(), no_fixed(&l));
        let air = l.zeros();
        let m = phi * 1.2 * l.h.powi(3);
        let mut ps = vec![];
        for k3 in 0..n {
            for j in 0..n {
                for i in 0..n {
                    ps.push(ParcelState {
                        position: Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k3 as f64 + 0.5)
                            * l.h,
                        velocity: Vector3::new(slip, 0.0, 0.0),
                        mass: m,
                        rate: k,
                        gravity: Vector3::zeros(),
                    });
                }
            }
        }
        (ex, air, ps)
    }

    fn slip_after(phi: f64, k: f64, dt: f64, steps: usize) -> f64 {
        let (mut ex, mut air, mut ps) = suspension(4, phi, k, 1.0);
        for _ in 0..steps {
            step_moving(&mut ex, &mut air, &mut ps, dt, false);
        }
        let l = ex.layout().clone();
        ps[0].velocity.x - l.sample(0, &air[0], &ps[0].position)
    }

    #[test]
    fn uniform_suspension_relaxes_at_the_two_way_rate() {
        let (phi, k) = (3.0, 2.0);
        // the discrete rate is exactly implicit Euler of k(1 + φ)
        let dt = 0.05;
        let s = slip_after(phi, k, dt, 1);
        assert!(
            (s - 1.0 / (1.0 + k * (1.0 + phi) * dt)).abs() < 1e-13,
            "{s}"
        );
        // and converges at first order to exp(−k(1+φ)t) at t = 0.2 s
        let t = 0.2;
        let exact = (-k * (1.0 + phi) * t).exp();
        let errs: Vec<f64> = [8, 16, 32, 64]
            .iter()
            .map(|&m| (slip_after(phi, k, t / m as f64, m) - exact).abs())
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (0.9..1.1).contains(&order),
                "order {order}, errors {errs:?}"
            );
        }
        // momentum of the mixture: mean velocity φ/(1+φ) of the initial slip
        let (mut ex, mut air, mut ps) = suspension(4, phi, k, 1.0);
        for _ in 0..200 {
            step_moving(&mut ex, &mut air, &mut ps, 0.05, false);
        }
        let u = ex.layout().sample(0, &air[0], &ps[5].position);
        assert!((u - phi / (1.0 + phi)).abs() < 1e-12, "{u}");
    }

    #[test]
    fn stiff_loading_is_stable() {
        // φ = 1000, dt = 100 τ, parcels scattered (non-uniform loading, lumping inexact)
        let (mut ex, mut air, mut ps) = random_box(6, 400, 1000.0, 5);
        for p in &mut ps {
            p.rate = 100.0 / 0.04;
        }

        let ke = |air: &[Vec<f64>; 3], ps: &[ParcelState], ex: &Exchange| {
            let mut e = ps
                .iter()
                .map(|p| 0.5 * p.mass * p.velocity.norm_squared())
                .sum::<f64>();
            for a in 0..3 {
                e += air[a]
                    .iter()
                    .zip(&ex.volumes()[a])
                    .map(|(u, v)| 0.6 * v * u * u)
                    .sum::<f64>();
            }
            e
        };
        let e0 = ke(&air, &ps, &ex);
        let mut max_ratio = 0.0f64;
        for _ in 0..100 {
            step(&mut ex, &mut air, &mut ps, 0.04);
            let e = ke(&air, &ps, &ex);
            assert!(e.is_finite());
            max_ratio = max_ratio.max(e / e0);
        }
        assert!(max_ratio <= 1.0, "kinetic energy grew: {max_ratio}");
        let fin = ke(&air, &ps, &ex) / e0;
        assert!(fin < 0.9, "no dissipation: {fin}");
        let umax = air.iter().flatten().fold(0.0f64, |m, u| m.max(u.abs()));
        let vmax = ps.iter().fold(0.0f64, |m, p| m.max(p.velocity.amax()));
        assert!(umax < 10.0 && vmax < 10.0, "{umax} {vmax}");
    }

    #[test]
    fn fixed_faces_take_the_wall_share() {
        let l = layout(3);
        let mut fixed = no_fixed(&l);
        fixed
            .iter_mut()
            .for_each(|f| f.iter_mut().for_each(|x| *x = true));
        let mut ex = Exchange::new(l.clone(), fixed);
        let mut air = l.zeros();
        let ps = [ParcelState {
            position: Vector3::new(0.4, 0.5, 0.6),
            velocity: Vector3::new(1.0, 2.0, 3.0),
            mass: 0.01,
            rate: 50.0,
            gravity: Vector3::zeros(),
        }];
        ex.predict([&air[0], &air[1], &air[2]], 1.2, &ps, 0.1);
        assert_eq!(ex.sample_star(&ps[0].position), Vector3::zeros());
        let v1 = [implicit_drop_velocity(&ps[0], &Vector3::zeros(), 0.1)];
        let [a0, a1, a2] = &mut air;
        ex.finish([a0, a1, a2], &ps, 0.1);
        let lost = (v1[0] - ps[0].velocity) * 0.01;
        assert!((ex.wall_momentum() + lost).norm() < 1e-15);
        assert!(air.iter().flatten().all(|u| *u == 0.0));
    }
}
