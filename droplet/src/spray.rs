//! A set of drops stored as a structure of arrays, stepped in parallel.

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::air::AirField;
use crate::drag::{DragLaw, dispatch};
use crate::error::{DropletError, finite, positive};
use crate::exchange::{Exchange, Slices};
use crate::integrator::Integrator;
use crate::model::Model;
use crate::real::{Real, to_f64};
use crate::sample::Consts;
use crate::slip::{SlipTables, for_step};
use crate::stepping::{BLOCK, Scratch, step_slices};

/// The field named by the error for a bad parcel weight.
pub(crate) const WEIGHT_FIELD: &str = "parcel weight (real drops per parcel)";

/// Drops per rayon task. Chunks are fixed, so results never depend on the thread count.
const CHUNK: usize = 4096;

/// A drop to add to a [`Spray`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewDrop<T> {
    /// Position x (m).
    pub position: Vector3<T>,
    /// Velocity u_p (m/s).
    pub velocity: Vector3<T>,
    /// Diameter D (m), > 0.
    pub diameter: T,
    /// Lifetime (s), > 0 (may be infinite): the drop expires when its age reaches it (the
    /// paper's step B2, "remove them after a constant time").
    pub lifetime: T,
}

impl<T: Real> NewDrop<T> {
    /// A drop from plain arrays: position (m), velocity (m/s), diameter (m), lifetime (s), for
    /// callers on another `nalgebra` version (or none).
    pub fn from_arrays(position: [T; 3], velocity: [T; 3], diameter: T, lifetime: T) -> Self {
        Self {
            position: Vector3::from(position),
            velocity: Vector3::from(velocity),
            diameter,
            lifetime,
        }
    }
}

/// A drop taken out of a [`Spray`] (expired or removed by a predicate), with its mass and
/// parcel weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RemovedDrop<T> {
    /// Position x (m).
    pub position: Vector3<T>,
    /// Velocity u_p (m/s).
    pub velocity: Vector3<T>,
    /// Diameter D (m).
    pub diameter: T,
    /// Mass m = ρ_p π D³/6 (kg) of one real drop, as [`Model::mass`] computes it.
    pub mass: f64,
    /// Age (s) when it was removed.
    pub age: f64,
    /// Parcel weight w: the number of real drops the parcel stood for (1 for a drop added by
    /// [`Spray::spawn`]; see [`Spray::spawn_weighted`]).
    pub weight: f64,
}

impl<T: Real> RemovedDrop<T> {
    /// Mass of the parcel w · m (kg): the water it takes out of the spray.
    pub fn parcel_mass(&self) -> f64 {
        self.weight * self.mass
    }

    /// Position (m) as a plain array.
    pub fn position_array(&self) -> [T; 3] {
        self.position.into()
    }

    /// Velocity (m/s) as a plain array.
    pub fn velocity_array(&self) -> [T; 3] {
        self.velocity.into()
    }
}

/// A read-only view of one drop, handed to [`Spray::remove_where`]'s predicate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropView<T> {
    /// Index in the arrays at the time of the call.
    pub index: usize,
    /// Position x (m).
    pub position: Vector3<T>,
    /// Velocity u_p (m/s).
    pub velocity: Vector3<T>,
    /// Diameter D (m).
    pub diameter: T,
    /// Age (s).
    pub age: f64,
    /// Parcel weight: the number of real drops the parcel stands for.
    pub weight: f64,
}

/// A set of drops with their model and integrator, stored as a structure of arrays:
/// positions (m), velocities (m/s), diameters (m), parcel weights, birth and expiry times (s).
///
/// Each stored drop is a *parcel* (a computational particle) standing for `w` real drops of
/// the same diameter, position and velocity (Crowe, Sharma & Stock 1977, *The
/// Particle-Source-In Cell (PSI-CELL) model for gas-droplet flows*, J. Fluids Eng. 99): the
/// weight w > 0 does not change the motion of the parcel (each real drop obeys Eqs. 11–13),
/// only the mass w · m it carries ([`Spray::parcel_mass`]) and the momentum it exchanges with
/// the air. [`Spray::spawn`] adds a parcel of weight 1, [`Spray::spawn_weighted`] any weight.
///
/// Ages are `time − birth`: nothing per drop is written for them while stepping, so a step
/// reads positions, velocities and diameters and writes positions and velocities only.
/// Expired drops (age ≥ lifetime) are taken out at the end of each [`Spray::step`] and returned
/// with their mass, in the order they were stored; the remaining drops keep their order.
#[derive(Debug, Clone)]
pub struct Spray<T: Real> {
    model: Model<T>,
    integrator: Integrator,
    positions: Vec<Vector3<T>>,
    velocities: Vec<Vector3<T>>,
    diameters: Vec<T>,
    weights: Vec<f64>,
    births: Vec<f64>,
    expiries: Vec<f64>,
    time: f64,
    next_expiry: f64,
}

impl<T: Real> Spray<T> {
    /// An empty set of drops, at time 0, moved by `model` with `integrator`.
    pub fn new(model: Model<T>, integrator: Integrator) -> Self {
        Self {
            model,
            integrator,
            positions: Vec::new(),
            velocities: Vec::new(),
            diameters: Vec::new(),
            weights: Vec::new(),
            births: Vec::new(),
            expiries: Vec::new(),
            time: 0.0,
            next_expiry: f64::INFINITY,
        }
    }

    /// The model.
    pub fn model(&self) -> &Model<T> {
        &self.model
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Changes the integrator.
    pub fn set_integrator(&mut self, integrator: Integrator) {
        self.integrator = integrator;
    }

    /// Number of drops.
    pub fn len(&self) -> usize {
        self.diameters.len()
    }

    /// Whether there are no drops.
    pub fn is_empty(&self) -> bool {
        self.diameters.is_empty()
    }

    /// Simulated time (s) since the set was made.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Positions (m).
    pub fn positions(&self) -> &[Vector3<T>] {
        &self.positions
    }

    /// Positions (m), to move drops (for example on a collision).
    pub fn positions_mut(&mut self) -> &mut [Vector3<T>] {
        &mut self.positions
    }

    /// Velocities (m/s).
    pub fn velocities(&self) -> &[Vector3<T>] {
        &self.velocities
    }

    /// Velocities (m/s), to change drops' velocities (for example on a bounce).
    pub fn velocities_mut(&mut self) -> &mut [Vector3<T>] {
        &mut self.velocities
    }

    /// Diameters (m).
    pub fn diameters(&self) -> &[T] {
        &self.diameters
    }

    /// Position (m) of drop `i` as a plain array.
    pub fn position_array(&self, i: usize) -> [T; 3] {
        self.positions[i].into()
    }

    /// Velocity (m/s) of drop `i` as a plain array.
    pub fn velocity_array(&self, i: usize) -> [T; 3] {
        self.velocities[i].into()
    }

    /// Parcel weights: the number of real drops each parcel stands for (> 0, finite).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Birth times (s).
    pub fn birth_times(&self) -> &[f64] {
        &self.births
    }

    /// Expiry times (s): birth time plus lifetime.
    pub fn expiry_times(&self) -> &[f64] {
        &self.expiries
    }

    /// Age (s) of drop `i`.
    pub fn age(&self, i: usize) -> f64 {
        self.time - self.births[i]
    }

    /// Ages (s) of all drops.
    pub fn ages(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.births.iter().map(|b| self.time - b)
    }

    /// Mass (kg) of drop `i`, [`Model::mass`] of its diameter.
    pub fn mass(&self, i: usize) -> f64 {
        self.model.mass(self.diameters[i])
    }

    /// Total mass (kg) of all drops, one real drop per parcel (the weights ignored; see
    /// [`Spray::total_parcel_mass`]).
    pub fn total_mass(&self) -> f64 {
        self.diameters.iter().map(|d| self.model.mass(*d)).sum()
    }

    /// Mass (kg) of parcel `i`: its weight times [`Spray::mass`], w_i · ρ_p π D_i³/6.
    pub fn parcel_mass(&self, i: usize) -> f64 {
        self.weights[i] * self.model.mass(self.diameters[i])
    }

    /// Total mass (kg) of the water the parcels stand for, Σ_i w_i m_i, summed in index order.
    pub fn total_parcel_mass(&self) -> f64 {
        self.diameters
            .iter()
            .zip(&self.weights)
            .map(|(d, w)| w * self.model.mass(*d))
            .sum()
    }

    /// Adds a drop, born now: a parcel of weight 1.
    ///
    /// # Errors
    /// [`DropletError::InvalidParameter`] for a zero, negative, NaN or infinite diameter, a
    /// lifetime that is not > 0 (infinite is allowed), or a non-finite position or velocity.
    pub fn spawn(&mut self, drop: NewDrop<T>) -> Result<(), DropletError> {
        self.spawn_weighted(drop, 1.0)
    }

    /// Adds a parcel standing for `weight` real drops like `drop`, born now. The parcel moves
    /// as one of its drops; it carries the mass `weight` · m ([`Spray::parcel_mass`]) and is
    /// handed back with its weight ([`RemovedDrop::weight`]). A parcel of a given mass M
    /// (kg) has weight M / [`Model::mass`]`(D)`.
    ///
    /// # Errors
    /// As [`Spray::spawn`], checked first; then [`DropletError::InvalidParameter`] with field
    /// `"parcel weight (real drops per parcel)"` for a weight that is not finite and > 0.
    /// Nothing is added on error.
    pub fn spawn_weighted(&mut self, drop: NewDrop<T>, weight: f64) -> Result<(), DropletError> {
        positive("diameter (m)", to_f64(drop.diameter))?;
        let life = to_f64(drop.lifetime);
        if life.is_nan() || life <= 0.0 {
            return Err(DropletError::InvalidParameter {
                field: "lifetime (s)",
                value: life,
                allowed: "> 0 (infinite allowed)".into(),
            });
        }
        for c in drop.position.iter() {
            finite("position (m)", to_f64(*c))?;
        }
        for c in drop.velocity.iter() {
            finite("velocity (m/s)", to_f64(*c))?;
        }
        positive(WEIGHT_FIELD, weight)?;
        let expiry = self.time + life;
        self.positions.push(drop.position);
        self.velocities.push(drop.velocity);
        self.diameters.push(drop.diameter);
        self.weights.push(weight);
        self.births.push(self.time);
        self.expiries.push(expiry);
        self.next_expiry = self.next_expiry.min(expiry);
        Ok(())
    }

    /// Adds several drops; stops at the first invalid one (the ones before it are added).
    ///
    /// # Errors
    /// As [`Spray::spawn`].
    pub fn spawn_all<I: IntoIterator<Item = NewDrop<T>>>(
        &mut self,
        drops: I,
    ) -> Result<usize, DropletError> {
        let mut n = 0;
        for d in drops {
            self.spawn(d)?;
            n += 1;
        }
        Ok(n)
    }

    /// Advances every drop by `dt` (s) in the air field `air`, then removes the drops whose age
    /// reached their lifetime and returns them.
    ///
    /// # Errors
    /// [`DropletError::InvalidParameter`] for a zero, negative or NaN `dt`, or a local air
    /// density from `air` outside 0 < ρ_a < ρ_p; the step is then abandoned part-way (some
    /// drops moved, the clock not advanced).
    pub fn step<A: AirField<T>>(
        &mut self,
        air: &A,
        dt: T,
    ) -> Result<Vec<RemovedDrop<T>>, DropletError> {
        let mut out = Vec::new();
        self.step_into(air, dt, &mut out)?;
        Ok(out)
    }

    /// As [`Spray::step`], appending the expired drops to `expired` (no allocation when none
    /// expire); returns how many expired.
    ///
    /// # Errors
    /// As [`Spray::step`].
    pub fn step_into<A: AirField<T>>(
        &mut self,
        air: &A,
        dt: T,
        expired: &mut Vec<RemovedDrop<T>>,
    ) -> Result<usize, DropletError> {
        positive("time step (s)", to_f64(dt))?;
        let c = Consts::new(&self.model, dt);
        let integ = self.integrator;
        let slip = for_step(&self.model, integ, &c);
        let slip = slip.as_deref();
        let (pos, vel, diam) = (&mut self.positions, &mut self.velocities, &self.diameters);
        dispatch!(self.model.law(), law => run(integ, law, &c, air, pos, vel, diam, slip))?;
        self.time += to_f64(dt);
        Ok(self.drain_expired_into(expired))
    }

    /// Advances every drop by `dt` (s) in `air` as [`Spray::step`] does (the same bits), and
    /// records in `exchange` what each parcel gave the air (two-way coupling): the impulse
    /// J_i = −w_i m_i (Δv_i − g′_i dt) (N·s) and the drag rate k_i (1/s), indexed like the drops
    /// after the step. Expired drops are **not** removed, so that the indices still match:
    /// splat the impulses, then call [`Spray::drain_expired_into`]. See [`crate::exchange`].
    ///
    /// # Errors
    /// As [`Spray::step`]; the contents of `exchange` are then unspecified.
    pub fn step_exchange<A: AirField<T>>(
        &mut self,
        air: &A,
        dt: T,
        exchange: &mut Exchange<T>,
    ) -> Result<(), DropletError> {
        positive("time step (s)", to_f64(dt))?;
        let c = Consts::new(&self.model, dt);
        let integ = self.integrator;
        let slip = for_step(&self.model, integ, &c);
        let slip = slip.as_deref();
        exchange.resize(self.len());
        let (pos, vel, diam) = (&mut self.positions, &mut self.velocities, &self.diameters);
        let (dv, k) = (&mut exchange.dv, &mut exchange.k);
        dispatch!(self.model.law(), law => run_exchange(integ, law, &c, air, pos, vel, diam, dv, k, slip))?;
        let (w, d, model) = (&self.weights, &self.diameters, &self.model);
        exchange.finish(|i| w[i] * model.mass(d[i]));
        self.time += to_f64(dt);
        Ok(())
    }

    /// Removes the drops whose age has reached their lifetime, appending them to `out`; returns
    /// how many. Ages within 10⁻⁹ s of the lifetime count as reached (clock round-off).
    pub fn drain_expired_into(&mut self, out: &mut Vec<RemovedDrop<T>>) -> usize {
        let now = self.time + 1e-9;
        if now < self.next_expiry {
            return 0;
        }
        let expiries = std::mem::take(&mut self.expiries);
        self.extract(|i, _| expiries[i] <= now, out, &expiries)
    }

    /// Removes every drop for which `remove` returns true and returns them with their mass (for
    /// example drops that fell back into the basin or left the domain).
    pub fn remove_where<P: FnMut(&DropView<T>) -> bool>(
        &mut self,
        mut remove: P,
    ) -> Vec<RemovedDrop<T>> {
        let mut out = Vec::new();
        let expiries = std::mem::take(&mut self.expiries);
        self.extract(|_, view| remove(view), &mut out, &expiries);
        out
    }

    /// Stable compaction: moves the kept drops to the front, appends the removed ones to `out`.
    /// `self.expiries` has been taken into `expiries` by the caller and is rebuilt here.
    fn extract<P: FnMut(usize, &DropView<T>) -> bool>(
        &mut self,
        mut remove: P,
        out: &mut Vec<RemovedDrop<T>>,
        expiries: &[f64],
    ) -> usize {
        let n = self.diameters.len();
        let mut kept = Vec::with_capacity(n);
        let mut w = 0;
        let mut next = f64::INFINITY;
        for i in 0..n {
            let view = DropView {
                index: i,
                position: self.positions[i],
                velocity: self.velocities[i],
                diameter: self.diameters[i],
                age: self.time - self.births[i],
                weight: self.weights[i],
            };
            if remove(i, &view) {
                out.push(RemovedDrop {
                    position: view.position,
                    velocity: view.velocity,
                    diameter: view.diameter,
                    mass: self.model.mass(view.diameter),
                    age: view.age,
                    weight: view.weight,
                });
            } else {
                self.positions[w] = self.positions[i];
                self.velocities[w] = self.velocities[i];
                self.diameters[w] = self.diameters[i];
                self.weights[w] = self.weights[i];
                self.births[w] = self.births[i];
                kept.push(expiries[i]);
                next = next.min(expiries[i]);
                w += 1;
            }
        }
        self.positions.truncate(w);
        self.velocities.truncate(w);
        self.diameters.truncate(w);
        self.weights.truncate(w);
        self.births.truncate(w);
        self.expiries = kept;
        self.next_expiry = next;
        n - w
    }
}

/// The parallel loop, specialised for one drag law and one integrator: fixed chunks of
/// [`CHUNK`] drops per rayon task, each stepped block by block with its own scratch; `slip`
/// is the step's [`SlipTables`], if it has one.
#[allow(clippy::too_many_arguments)]
fn run<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    pos: &mut [Vector3<T>],
    vel: &mut [Vector3<T>],
    diam: &[T],
    slip: Option<&SlipTables>,
) -> Result<(), DropletError> {
    let arch = pulp::Arch::new();
    pos.par_chunks_mut(CHUNK)
        .zip(vel.par_chunks_mut(CHUNK))
        .zip(diam.par_chunks(CHUNK))
        .try_for_each(|((xs, vs), ds)| {
            arch.dispatch(StepOp {
                integ,
                law,
                c,
                air,
                xs,
                vs,
                ds,
                slip,
            })
        })
}

struct StepOp<'a, T: Real, L: ?Sized, A> {
    integ: Integrator,
    law: &'a L,
    c: &'a Consts<T>,
    air: &'a A,
    xs: &'a mut [Vector3<T>],
    vs: &'a mut [Vector3<T>],
    ds: &'a [T],
    slip: Option<&'a SlipTables>,
}

impl<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>> pulp::WithSimd for StepOp<'_, T, L, A> {
    type Output = Result<(), DropletError>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        // The scratch is a local of the vectorised function, so that the compiler knows it
        // aliases neither the drops nor a drag table.
        let mut s = Scratch::<T, BLOCK>::new();
        step_slices(
            self.integ,
            self.law,
            self.c,
            self.air,
            self.xs,
            self.vs,
            self.ds,
            &mut s,
            &mut (),
            self.slip,
        )
    }
}

/// [`run`], also writing each drop's drag velocity change and drag rate.
#[allow(clippy::too_many_arguments)]
fn run_exchange<T: Real, L: DragLaw<T> + ?Sized, A: AirField<T>>(
    integ: Integrator,
    law: &L,
    c: &Consts<T>,
    air: &A,
    pos: &mut [Vector3<T>],
    vel: &mut [Vector3<T>],
    diam: &[T],
    dv: &mut [Vector3<T>],
    k: &mut [T],
    slip: Option<&SlipTables>,
) -> Result<(), DropletError> {
    pos.par_chunks_mut(CHUNK)
        .zip(vel.par_chunks_mut(CHUNK))
        .zip(diam.par_chunks(CHUNK))
        .zip(dv.par_chunks_mut(CHUNK).zip(k.par_chunks_mut(CHUNK)))
        .try_for_each(|(((xs, vs), ds), (dv, k))| {
            let mut s = Scratch::<T, BLOCK>::new();
            step_slices(
                integ,
                law,
                c,
                air,
                xs,
                vs,
                ds,
                &mut s,
                &mut Slices { dv, k },
                slip,
            )
        })
}
