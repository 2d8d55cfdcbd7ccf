//! Stage B's two-way drop–air momentum exchange (`cloud.coupling = "two-way"`, issue 12 item 1):
//! the scheme of [`crate::two_way`] applied to the integrated drops of
//! [`crate::spray::SprayPhase`] and the air of [`crate::cloud::Cloud`].
//!
//! Per step (B3): every integrated drop inside the grid becomes a [`ParcelState`] (mass =
//! its parcel's water mass, kg; drag rate `k = (a − g′)·w/|w|²` (1/s) from the drop model's
//! Eqs. (11)–(13) acceleration at the start-of-step slip `w`, in the local Eq. (16) air
//! density); [`Exchange::predict`] gives the cell-implicit air `u*`; the drops are stepped by
//! the scene's integrator in `u*` ([`StarAir`]); [`Exchange::finish`] gives the air `u*` and
//! [`Exchange::correct`] returns the difference between the integrator's step and the linear
//! one, so drops + air exchange momentum exactly (walls and solid faces take their shares,
//! [`AirCoupling::wall_momentum`]). Drops outside the grid carry no mass in the exchange (the
//! air there is still and not simulated). Tracer parcels (Stokes-time shortcut) stay one-way.
//!
//! The exchange writes the faces it touched straight into the grid's velocity
//! (`StableFluids::edit_velocity`, which applies the boundary conditions again afterwards):
//! O(touched faces) per step, the same state as the earlier whole-grid `set_velocity_fn`
//! write-back (O(faces), a closure call and three index roundings per face). The
//! `add_impulses` of h-sf's f400482 splats point impulses with face-independent shares, the
//! variant `two_way.rs` shows to amplify kinetic energy at high loading, so it is not used.

use nalgebra::Vector3;
use waterfall_droplet::AirField;
use waterfall_stable_fluids::StableFluids;

use crate::cloud::CloudAir;
use crate::two_way::{Exchange, FaceLayout, ParcelState};

/// The air the drops are stepped in under two-way coupling: the predicted `u*` inside the
/// grid (m/s), still air outside; the density of [`CloudAir`].
pub struct StarAir<'a> {
    /// The exchange after [`Exchange::predict`].
    pub exchange: &'a Exchange,
    /// The grid (for `contains` and the Eq. 16 density).
    pub fluid: &'a StableFluids,
}

impl AirField<f64> for StarAir<'_> {
    #[inline]
    fn velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        if self.fluid.contains(x) {
            self.exchange.sample_star(x)
        } else {
            Vector3::zeros()
        }
    }
    #[inline]
    fn density(&self, x: &Vector3<f64>) -> Option<f64> {
        CloudAir { fluid: self.fluid }.density(x)
    }
}

/// The exchange on the scene's cloud grid and its scratch state.
#[derive(Debug)]
pub struct AirCoupling {
    exchange: Exchange,
    /// Parcel states of the current step.
    pub(crate) states: Vec<ParcelState>,
    rho: f64,
    wall: Vector3<f64>,
}

impl AirCoupling {
    /// The exchange on `fluid`'s grid with background air density `rho` (kg/m³). Faces the
    /// solver holds fixed are found by probing: a scratch copy of the configuration is given a
    /// uniform odd velocity and the faces the boundary conditions change are marked fixed.
    ///
    /// # Errors
    /// [`waterfall_stable_fluids::FluidError`] if the scratch grid cannot be made.
    pub fn new(
        fluid: &StableFluids,
        rho: f64,
    ) -> Result<Self, waterfall_stable_fluids::FluidError> {
        let layout = FaceLayout::of(fluid.grid());
        let mut probe = StableFluids::new(fluid.config().clone())?;
        if fluid.solid().iter().any(|s| *s) {
            probe.set_solid_mask(fluid.solid())?;
        }
        const P: f64 = 0.271_828_183_7;
        probe.set_velocity_fn(|_| Vector3::new(P, P, P));
        let vel = probe.velocity();
        let fixed =
            [&vel.u.data, &vel.v.data, &vel.w.data].map(|d| d.iter().map(|x| *x != P).collect());
        Ok(Self {
            exchange: Exchange::new(layout, fixed),
            states: Vec::new(),
            rho,
            wall: Vector3::zeros(),
        })
    }

    /// The exchange (after `AirCoupling::predict`, `u*` is in it).
    pub fn exchange(&self) -> &Exchange {
        &self.exchange
    }

    /// The parcel states of the last step (mass 0 for drops outside the grid).
    pub fn states(&self) -> &[ParcelState] {
        &self.states
    }

    /// Momentum given to walls and solids since the start (kg m/s).
    pub fn wall_momentum(&self) -> Vector3<f64> {
        self.wall
    }

    /// Air momentum `Σ_f ρ V_f u_f` of `fluid` at the background density (kg m/s).
    pub fn air_momentum(&self, fluid: &StableFluids) -> Vector3<f64> {
        let v = fluid.velocity();
        self.exchange
            .air_momentum([&v.u.data, &v.v.data, &v.w.data], self.rho)
    }

    /// The predictor `u*` from `fluid`'s air and [`AirCoupling::states`] for a step `dt` (s).
    pub(crate) fn predict(&mut self, fluid: &StableFluids, dt: f64) {
        let v = fluid.velocity();
        self.exchange.predict(
            [&v.u.data, &v.v.data, &v.w.data],
            self.rho,
            &self.states,
            dt,
        );
    }

    /// Returns the impulses of the drops that moved to `new_velocity` to `fluid` (finish +
    /// correct, then the write-back).
    pub(crate) fn finish(
        &mut self,
        fluid: &mut StableFluids,
        new_velocity: &[Vector3<f64>],
        dt: f64,
    ) {
        if self.states.iter().all(|p| p.mass == 0.0) {
            // no drop in the grid: nothing to return, skip the O(faces) write-back
            return;
        }
        // finish resets the wall sum, correct adds to it: after both it is this step's.
        // Both write the touched faces in place; the boundary conditions are applied again
        // after them (`edit_velocity`, the same state as a whole-grid `set_velocity_fn`
        // write-back at the cost of the touched faces).
        let ex = &mut self.exchange;
        let (states, rho) = (&self.states, self.rho);
        fluid.edit_velocity(|[a0, a1, a2]| {
            ex.finish([&mut *a0, &mut *a1, &mut *a2], states, dt);
            ex.correct([a0, a1, a2], rho, states, new_velocity, dt);
        });
        self.wall += self.exchange.wall_momentum();
    }
}
