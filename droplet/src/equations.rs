//! The paper's printed equations as plain functions, including the erratum of Eq. (10).
//!
//! Velocities in m/s, diameters in m, densities in kg/m³, forces in N.

use nalgebra::Vector3;

use crate::real::{Real, lit};

fn frontal_area<T: Real>(d: T) -> T {
    T::pi() * d * d / lit(4.0)
}

/// Eq. (10) **as printed**: F_air = ½ π (D_p/2)² ρ_a C_r |u_p| u_p (N).
///
/// This points along +u_p: taken literally it *accelerates* the particle (see
/// `docs/droplet.md`, "Errata"). Kept only to show the erratum; use
/// [`eq10_air_resistance_corrected`].
pub fn eq10_air_resistance_as_printed<T: Real>(
    d: T,
    rho_a: T,
    cr: T,
    u_p: &Vector3<T>,
) -> Vector3<T> {
    u_p * (lit::<T>(0.5) * frontal_area(d) * rho_a * cr * u_p.norm())
}

/// Eq. (10) corrected: F_air = −½ π (D_p/2)² ρ_a C_r |u_p| u_p (N), opposing the motion through
/// still air. It is Eq. (12) with u_a = 0.
pub fn eq10_air_resistance_corrected<T: Real>(
    d: T,
    rho_a: T,
    cr: T,
    u_p: &Vector3<T>,
) -> Vector3<T> {
    -eq10_air_resistance_as_printed(d, rho_a, cr, u_p)
}

/// Eq. (12): F_r = ½ π (D_p/2)² ρ_a C_r |u_a − u_p| (u_a − u_p) (N), as printed (the sign is
/// right: the drag pulls the drop towards the air velocity).
pub fn eq12_drag_force<T: Real>(
    d: T,
    rho_a: T,
    cr: T,
    u_p: &Vector3<T>,
    u_a: &Vector3<T>,
) -> Vector3<T> {
    let w = u_a - u_p;
    w * (lit::<T>(0.5) * frontal_area(d) * rho_a * cr * w.norm())
}

/// Eq. (13): F_b = (ρ_p − ρ_a)(π D_p³/6) g (N), as printed (along g for a drop heavier than air).
pub fn eq13_gravity_buoyancy_force<T: Real>(
    d: T,
    rho_p: T,
    rho_a: T,
    g: &Vector3<T>,
) -> Vector3<T> {
    g * ((rho_p - rho_a) * T::pi() * d * d * d / lit(6.0))
}

/// Eq. (11) solved for the acceleration with the paper's constant C_r (m/s²):
/// du_p/dt = (F_r + F_b) / (ρ_p π D_p³/6).
pub fn eq11_acceleration<T: Real>(
    d: T,
    rho_p: T,
    rho_a: T,
    cr: T,
    u_p: &Vector3<T>,
    u_a: &Vector3<T>,
    g: &Vector3<T>,
) -> Vector3<T> {
    let m = rho_p * T::pi() * d * d * d / lit(6.0);
    (eq12_drag_force(d, rho_a, cr, u_p, u_a) + eq13_gravity_buoyancy_force(d, rho_p, rho_a, g)) / m
}
