//! The per-step neighbourhood of the fluid: the cell sort of the candidate particles, the fluid
//! and boundary neighbour lists, and the density sums fused into the search.

use std::time::Instant;

use nalgebra::SVector;
use rayon::prelude::*;

use super::float::SolverFloat;
use super::fused_kernels::Kernels;
use super::particles::{Boundary, Fluid};
use super::report::StepTimings;
use crate::neighbours::grid::{Grid, NeighbourChunk, neighbour_lists_sum};

/// The fluid grid, the neighbour lists (chunks of `CHUNK` queries) and the fused density sums
/// of the last sort.
#[derive(Debug, Clone, Default)]
pub(super) struct Neighbourhood<T: SolverFloat, const D: usize> {
    /// The cell grid of the fluid particles.
    pub grid: Grid<T, D>,
    /// Fluid neighbours (self included) of each fluid particle.
    pub fluid: Vec<NeighbourChunk>,
    /// Boundary neighbours of each fluid particle.
    pub boundary: Vec<NeighbourChunk>,
    /// `Σ_j W_d(x_ij)` over the fluid neighbours, 1/m^D.
    pub fluid_sum: Vec<T>,
    /// `Σ_k ψ_k W_d(x_ik)` over the boundary neighbours, kg/m^D.
    pub boundary_sum: Vec<T>,
    /// The permutation of the last sort: particle `i` of the sorted arrays is candidate
    /// `perm[i]` (DFSPH carries its warm-start pressures through it).
    pub perm: Vec<u32>,
}

impl<T: SolverFloat, const D: usize> Neighbourhood<T, D> {
    /// Sorts the candidate particles (`xs`, `vs`, `ids`) by cell into `next` (x, v, id) and
    /// builds the neighbour lists with the density sums fused in; records the phase times.
    #[allow(clippy::too_many_arguments)]
    pub fn sort_into(
        &mut self,
        kernels: &Kernels<T>,
        boundary: &Boundary<T, D>,
        xs: &[SVector<T, D>],
        vs: &[SVector<T, D>],
        ids: &[u64],
        next: &mut Fluid<T, D>,
        timings: &mut StepTimings,
    ) {
        let t0 = Instant::now();
        let (grid, perm) = Grid::build_with(xs, kernels.h, false);
        let n = xs.len();
        next.resize(n);
        next.x
            .par_iter_mut()
            .zip(next.v.par_iter_mut())
            .zip(next.id.par_iter_mut())
            .zip(perm.par_iter())
            .for_each(|(((x, v), id), &j)| {
                *x = xs[j as usize];
                *v = vs[j as usize];
                *id = ids[j as usize];
            });
        self.grid = grid;
        self.perm = perm;
        let t1 = Instant::now();
        timings.sort = (t1 - t0).as_secs_f64();
        // Neighbour lists with the density sums fused in: fluid Σ_j W_d, boundary Σ_k ψ_k W_d.
        let k = *kernels;
        self.fluid_sum.resize(n, T::zero());
        self.boundary_sum.resize(n, T::zero());
        neighbour_lists_sum(
            &self.grid,
            &next.x,
            &next.x,
            k.h2,
            true,
            &mut self.fluid,
            &mut self.fluid_sum,
            |_, r2| k.w_density(r2),
        );
        let psi = &boundary.psi;
        neighbour_lists_sum(
            &boundary.grid,
            &boundary.x,
            &next.x,
            k.h2,
            false,
            &mut self.boundary,
            &mut self.boundary_sum,
            |b, r2| psi[b] * k.w_density(r2),
        );
        timings.neighbours_density = t1.elapsed().as_secs_f64();
    }
}
