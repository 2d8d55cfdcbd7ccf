//! Face-level momentum exchange (issue 12, two-way coupling): `add_face_velocity` (dense
//! increments) and `add_face_impulses` (sparse impulses) change exactly the free faces, and the
//! applied plus the refused (fixed-face) momentum equals what was given, to round-off.
use waterfall_stable_fluids::{nalgebra::Vector3, *};

/// A closed box with a solid block (fixed faces inside the domain too), no gravity.
fn boxed(periodic: bool) -> StableFluids {
    let grid = GridSpec::new([10, 8, 6], 0.5, Vector3::zeros()).unwrap();
    let mut cfg = FluidConfig::new(grid);
    cfg.boundaries = if periodic {
        Boundaries::periodic()
    } else {
        Boundaries::closed_box()
    };
    cfg.gravity = 0.0;
    let mut f = StableFluids::new(cfg).unwrap();
    f.set_solid_sdf(|x| (x - Vector3::new(2.5, 2.0, 1.5)).amax() - 0.6)
        .unwrap();
    f.set_velocity_fn(|x| Vector3::new(x.y.sin(), x.z.cos(), 0.3 * x.x));
    f
}

/// A deterministic pseudo-random sequence in [−1, 1).
fn rng(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn faces(f: &StableFluids) -> [Vec<f64>; 3] {
    let v = f.velocity();
    [v.u.data.clone(), v.v.data.clone(), v.w.data.clone()]
}

#[test]
fn dense_increments_change_exactly_the_free_faces_and_conserve_momentum() {
    let mut f = boxed(false);
    let rho = f.ambient_air().density();
    let vol = f.grid().cell_volume();
    let before = faces(&f);
    let p0 = f.velocity_volume_integral() * rho;
    let mut s = 7u64;
    let du: [Vec<f64>; 3] =
        std::array::from_fn(|a| before[a].iter().map(|_| rng(&mut s)).collect());
    let held = f.add_face_velocity([&du[0], &du[1], &du[2]]).unwrap();
    let after = faces(&f);
    let mut given = Vector3::zeros();
    let mut nfixed = 0;
    for a in 0..3 {
        let fixed = f.fixed_faces(a);
        for i in 0..before[a].len() {
            given[a] += du[a][i] * vol * rho;
            if fixed[i] {
                nfixed += 1;
                assert_eq!(after[a][i], before[a][i], "fixed face {a}/{i} changed");
            } else {
                assert_eq!(after[a][i], before[a][i] + du[a][i], "free face {a}/{i}");
            }
        }
    }
    assert!(
        nfixed > 100,
        "the box must have walls and solid faces ({nfixed})"
    );
    let applied = f.velocity_volume_integral() * rho - p0;
    let err = (applied + held * rho - given).norm();
    assert!(
        err <= 1e-12 * given.norm().max(1.0),
        "applied {applied:?} + held {:?} != given {given:?}",
        held * rho
    );
    assert!(held.norm() > 0.0, "fixed faces must refuse their share");
}

#[test]
fn sparse_impulses_are_applied_or_returned_exactly() {
    let mut f = boxed(false);
    let rho = 1.2;
    let vol = f.grid().cell_volume();
    let mut s = 11u64;
    for a in 0..3 {
        let n = f.velocity().component(a).data.len();
        let fixed = f.fixed_faces(a);
        let list: Vec<(usize, f64)> = (0..300)
            .map(|_| {
                let i = (((rng(&mut s) + 1.0) * 0.5 * n as f64) as usize).min(n - 1);
                (i, 1e-3 * rng(&mut s))
            })
            .collect();
        let before = f.velocity().component(a).data.clone();
        let p0 = f.velocity_volume_integral()[a] * rho;
        let held = f.add_face_impulses(a, &list, rho).unwrap();
        let want_held: f64 = list.iter().filter(|p| fixed[p.0]).map(|p| p.1).sum();
        assert_eq!(held, want_held);
        let total: f64 = list.iter().map(|p| p.1).sum();
        let applied = f.velocity_volume_integral()[a] * rho - p0;
        assert!(
            (applied + held - total).abs() <= 1e-13,
            "component {a}: applied {applied:e} + held {held:e} != {total:e}"
        );
        let after = &f.velocity().component(a).data;
        for i in 0..n {
            if fixed[i] {
                assert_eq!(after[i], before[i]);
            }
        }
        // one face alone: Δu = J / (ρ h³)
        let free = (0..n).find(|i| !fixed[*i]).unwrap();
        let u0 = f.velocity().component(a).data[free];
        f.add_face_impulses(a, &[(free, 0.25)], rho).unwrap();
        let du = f.velocity().component(a).data[free] - u0;
        assert!((du - 0.25 / (rho * vol)).abs() <= 1e-15 * du.abs().max(1.0) * 8.0);
    }
}

#[test]
fn bad_face_writes_are_refused_and_change_nothing() {
    let mut f = boxed(true);
    let before = faces(&f);
    let mut du = before.clone().map(|v| vec![0.0; v.len()]);
    du[1].pop();
    assert!(matches!(
        f.add_face_velocity([&du[0], &du[1], &du[2]]),
        Err(FluidError::WrongLength { .. })
    ));
    let mut du = before.clone().map(|v| vec![0.0; v.len()]);
    du[2][5] = f64::NAN;
    assert!(f.add_face_velocity([&du[0], &du[1], &du[2]]).is_err());
    // the periodic copy of face 0 along x (u: nx + 1 faces per row)
    let mut du = before.clone().map(|v| vec![0.0; v.len()]);
    du[0][1] = 1.0;
    du[0][10] = 1.0;
    let e = f.add_face_velocity([&du[0], &du[1], &du[2]]).unwrap_err();
    assert!(
        matches!(
            e,
            FluidError::InvalidFace {
                component: 0,
                index: 10,
                ..
            }
        ),
        "{e}"
    );
    assert!(f.add_face_impulses(3, &[(0, 1.0)], 1.2).is_err());
    assert!(
        f.add_face_impulses(0, &[(0, 1.0), (1 << 30, 1.0)], 1.2)
            .is_err()
    );
    assert!(f.add_face_impulses(0, &[(0, f64::INFINITY)], 1.2).is_err());
    assert!(f.add_face_impulses(0, &[(0, 1.0)], 0.0).is_err());
    assert!(f.add_face_impulses(0, &[(10, 1.0)], 1.2).is_err());
    assert_eq!(faces(&f), before, "a refused write changed the velocity");
    // face 0 carries the impulse to its periodic copy
    f.add_face_impulses(0, &[(0, 1.0)], 1.2).unwrap();
    let v = &f.velocity().u.data;
    assert_eq!(v[0], v[10]);
    assert_ne!(v[0], before[0][0]);
}

/// `edit_velocity` (in-place face writes, boundary conditions re-applied) gives the state,
/// bit for bit, of a whole-grid `set_velocity_fn` write-back of the same face values (the
/// write-back the coupling used before), with and without periodic axes; likewise
/// `set_temperature` against `set_temperature_fn`.
#[test]
fn in_place_face_writes_equal_the_whole_grid_write_back() {
    for periodic in [false, true] {
        let mut a = boxed(periodic);
        let mut b = boxed(periodic);
        let g = a.grid().clone();
        let mut s = 11u64;
        let mut want = faces(&a);
        for comp in &mut want {
            for v in comp.iter_mut().step_by(3) {
                *v += rng(&mut s);
            }
        }
        a.edit_velocity(|[u, v, w]| {
            u.copy_from_slice(&want[0]);
            v.copy_from_slice(&want[1]);
            w.copy_from_slice(&want[2]);
        });
        let n: [[usize; 3]; 3] = std::array::from_fn(|c| {
            let mut n = g.dims;
            n[c] += 1;
            n
        });
        let idx = |c: usize, x: &Vector3<f64>| {
            let e: [usize; 3] = std::array::from_fn(|e| {
                let off = if e == c { 0.0 } else { 0.5 };
                let q = ((x[e] - g.origin[e]) / g.cell_size - off).round().max(0.0) as usize;
                q.min(n[c][e] - 1)
            });
            e[0] + n[c][0] * (e[1] + n[c][1] * e[2])
        };
        b.set_velocity_fn(|x| {
            Vector3::new(want[0][idx(0, x)], want[1][idx(1, x)], want[2][idx(2, x)])
        });
        assert_eq!(faces(&a), faces(&b), "periodic {periodic}");
        let t: Vec<f64> = (0..g.cell_count())
            .map(|i| 280.0 + 0.01 * i as f64)
            .collect();
        a.set_temperature(t.clone()).unwrap();
        let [nx, ny, _] = g.dims;
        b.set_temperature_fn(|x| {
            let c: [usize; 3] = std::array::from_fn(|e| {
                ((x[e] - g.origin[e]) / g.cell_size - 0.5).round() as usize
            });
            t[c[0] + nx * (c[1] + ny * c[2])]
        })
        .unwrap();
        assert_eq!(a.temperature_field().values, b.temperature_field().values);
        assert!(a.set_temperature(vec![280.0; 3]).is_err());
        assert!(a.set_temperature(vec![-1.0; g.cell_count()]).is_err());
    }
}
