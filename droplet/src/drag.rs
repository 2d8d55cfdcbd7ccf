//! Drag laws: the drag coefficient C_d of a drop as a function of its Reynolds number
//! Re = ρ_a |u_a − u_p| D / μ_a (and, for deformed drops, of its Weber number), behind one
//! interface, [`DragLaw`], and one runtime choice, [`Drag`].
//!
//! Every law is written as the product C_d·Re, which stays finite as Re → 0 (Stokes:
//! C_d·Re = 24). With it the drag acceleration of Eqs. (11)–(12) is
//!
//! ```text
//! F_r / m = k (u_a − u_p),   k(s) = α · (C_d Re)(β s),   α = 3 μ_a / (4 ρ_p D²),   β = ρ_a D / μ_a
//! ```
//!
//! with s = |u_a − u_p| the slip speed (m/s), k the drag rate (1/s), α (1/s) and β (s/m)
//! the per-drop scales held in [`DragScales`]. The paper's constant coefficient C_r is the
//! law [`ConstantCr`] (C_d·Re = C_r Re, so k = α β C_r s).
//!
//! The laws in the order of the evidence: their largest error in the terminal velocity of the
//! water drops Gunn & Kinzer (1949) measured in still air, 0.078–5.8 mm (`docs/droplet.md`,
//! Validation; asserted in the tests). [`Drag::spray_default`] is the first.
//!
//! | law | C_d(Re) | stated validity | worst error, D ≤ 1 mm / whole table |
//! |---|---|---|---|
//! | [`DeformedDrop`] of [`Morrison`] ([`MorrisonTable`] in [`Drag::spray_default`]) | C_d,sphere (1 + 2.632 y), y = min(We/24, 1) | water drops in air, D ≲ 6 mm (y < 1) | 3.6 % / 7.9 % |
//! | [`DeformedDrop`] of [`CliftGauvin::barati`] | as above | as above | 10.7 % / 10.7 % |
//! | [`SchillerNaumann`] | 24/Re (1 + 0.15 Re^0.687); 0.44 above Re = 1000 | Re ≤ 1000 / > 1000 | 10.6 % / 30.3 % |
//! | [`Morrison`] | 24/Re + 2.6 (Re/5)/(1+(Re/5)^1.52) + 0.411 (Re/263000)^−7.94/(1+(Re/263000)^−8) + Re^0.8/461000 | Re ≤ 10⁶ (rigid sphere) | 3.1 % / 36.1 % |
//! | [`CliftGauvin`] (Barati, classic) | 24/Re (1 + a Re^b) + c/(1 + A Re^−e) | up to the drag crisis, Re ≲ 2·10⁵ | 10.7 % / 37.9 %; 10.6 % / 38.9 % |
//! | [`ConstantCr`] (the paper's, C_r = 0.44) | C_r | Newton regime, 10³ ≲ Re ≲ 2·10⁵ for a rigid sphere | 670 % / 670 % |
//! | [`Stokes`] | 24/Re | Re ≤ 0.3 | 643 % / 10⁴ % (valid below 40 µm only) |

use std::sync::{Arc, LazyLock};

use crate::error::{DropletError, positive};
use crate::real::{Real, lit, to_f64};
use crate::solve::{bisect_terminal, newton_implicit};
use crate::table::LawTable;

/// Per-drop scales of the drag rate k(s) = α (C_d Re)(β s) (see the [module](self) docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragScales<T> {
    /// α = 3 μ_a / (4 ρ_p D²) (1/s).
    pub alpha: T,
    /// β = ρ_a D / μ_a (s/m): Re = β s.
    pub beta: T,
    /// We/Re² = μ_a² / (ρ_a D σ) (dimensionless), so that the Weber number
    /// We = ρ_a s² D / σ = Re² · `we_per_re2`.
    pub we_per_re2: T,
}

impl<T: Real> DragScales<T> {
    /// Scales of a drop of diameter `d` (m) and density `rho_p` (kg/m³) with surface tension
    /// `sigma` (N/m) in air of density `rho_a` (kg/m³) and viscosity `mu` (Pa·s).
    #[inline(always)]
    pub fn new(d: T, rho_p: T, sigma: T, rho_a: T, mu: T) -> Self {
        let alpha = lit::<T>(0.75) * mu / (rho_p * d * d);
        let beta = rho_a * d / mu;
        let we_per_re2 = mu * mu / (rho_a * d * sigma);
        Self {
            alpha,
            beta,
            we_per_re2,
        }
    }

    /// Drag rate k = α (C_d Re)(β s) (1/s) at slip speed `s` (m/s), for `law`.
    #[inline(always)]
    pub fn rate<L: DragLaw<T> + ?Sized>(&self, law: &L, s: T) -> T {
        self.alpha * law.cd_re(self.beta * s, self.we_per_re2).0
    }
}

/// A drag law: C_d·Re as a function of the Reynolds number.
///
/// Only [`DragLaw::cd_re`] is required. The default solvers work for any law whose drag force
/// (∝ C_d Re²) grows with the slip speed; laws with a closed form override them.
pub trait DragLaw<T: Real>: Send + Sync {
    /// Returns `(C_d·Re, Re · d(C_d·Re)/dRe)` at Reynolds number `re ≥ 0`, where the Weber
    /// number is We = re² · `we_per_re2` (used only by deformation-corrected laws).
    fn cd_re(&self, re: T, we_per_re2: T) -> (T, T);

    /// The drag coefficient C_d (dimensionless) at `re > 0`.
    fn drag_coefficient(&self, re: T, we_per_re2: T) -> T {
        self.cd_re(re, we_per_re2).0 / re
    }

    /// A short name for tables (for example `"Schiller-Naumann"`).
    fn name(&self) -> String;

    /// Solves the drag-implicit (backward Euler) speed equation s + h·k(s)·s = r for s ≥ 0,
    /// with `h` the step (s), `r ≥ 0` (m/s). Default: Newton's method safeguarded by
    /// bisection in the bracket [r/(1 + h k(r)), r].
    fn implicit_slip_speed(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        newton_implicit(|re| self.cd_re(re, sc.we_per_re2), r, h * sc.alpha, sc.beta)
    }

    /// The ratio s/r = 1/(1 + h k(s)) of [`DragLaw::implicit_slip_speed`] (1 at r = 0): the
    /// factor by which a drag-implicit step shrinks the slip. Laws with a closed form override
    /// it to save a division.
    #[inline(always)]
    fn implicit_slip_ratio(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        if r > T::zero() {
            self.implicit_slip_speed(r, h, sc) / r
        } else {
            T::one()
        }
    }

    /// Solves the terminal condition k(s)·s = `g_eff` (m/s²) for the slip speed s (m/s).
    /// Default: bisection after doubling an upper bracket from 1 m/s up to 10⁶ m/s; `None` if
    /// no bracket is found.
    fn terminal_slip_speed(&self, g_eff: T, sc: &DragScales<T>) -> Option<T> {
        bisect_terminal(|s| sc.rate(self, s), g_eff)
    }

    /// Whether [`DragLaw::cd_re`] is branch-free and calls no library function (a table or
    /// plain arithmetic): then the stepping loop runs the Newton iteration of
    /// [`DragLaw::implicit_slip_speed`] lane by lane over a block of drops, a fixed number of
    /// iterations, so that it vectorises, and finishes the few unconverged drops with
    /// `implicit_slip_speed` itself. Same bits either way; a law that overrides
    /// `implicit_slip_speed` must return `false`. Default `false`.
    #[inline(always)]
    fn lane_newton(&self) -> bool {
        false
    }
}

/// The paper's constant drag coefficient C_r (Eq. 12): C_d = C_r, so C_d·Re = C_r·Re and the
/// drag is quadratic in the slip speed.
///
/// Valid where a sphere's C_d is flat, the Newton regime 10³ ≲ Re ≲ 2·10⁵ (C_d ≈ 0.44), and as a
/// fit over a narrow band of drop sizes elsewhere (see `docs/droplet.md`). Terminal speed in
/// closed form: v_t = √(4 g D (ρ_p − ρ_a) / (3 ρ_a C_r)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantCr<T> {
    cr: T,
}

impl<T: Real> ConstantCr<T> {
    /// C_r of a rigid sphere in the Newton regime, 0.44.
    pub const NEWTON: f64 = 0.44;

    /// The law C_d = `cr` (dimensionless).
    ///
    /// # Errors
    /// [`DropletError::InvalidParameter`] unless `cr` is finite and > 0.
    pub fn new(cr: T) -> Result<Self, DropletError> {
        positive("drag coefficient C_r", to_f64(cr))?;
        Ok(Self { cr })
    }

    /// The coefficient C_r.
    pub fn cr(&self) -> T {
        self.cr
    }
}

impl<T: Real> DragLaw<T> for ConstantCr<T> {
    #[inline(always)]
    fn cd_re(&self, re: T, _: T) -> (T, T) {
        (self.cr * re, self.cr * re)
    }

    fn name(&self) -> String {
        format!("constant C_r = {:.3}", to_f64(self.cr))
    }

    /// Closed form: s + h α β C_r s² = r ⇒ s = 2r / (1 + √(1 + 4 h α β C_r r)).
    #[inline(always)]
    fn implicit_slip_speed(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        let c = h * sc.alpha * sc.beta * self.cr;
        lit::<T>(2.0) * r / (T::one() + (T::one() + lit::<T>(4.0) * c * r).sqrt())
    }

    /// Closed form: s/r = 2 / (1 + √(1 + 4 h α β C_r r)).
    #[inline(always)]
    fn implicit_slip_ratio(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        let c = h * sc.alpha * sc.beta * self.cr;
        lit::<T>(2.0) / (T::one() + (T::one() + lit::<T>(4.0) * c * r).sqrt())
    }

    /// Closed form: s = √(g_eff / (α β C_r)).
    fn terminal_slip_speed(&self, g_eff: T, sc: &DragScales<T>) -> Option<T> {
        Some((g_eff / (sc.alpha * sc.beta * self.cr)).sqrt())
    }
}

/// Stokes drag, C_d = 24/Re (C_d·Re = 24): linear in the slip speed, drag rate
/// k = 18 μ_a / (ρ_p D²) = 1/τ with τ = ρ_p D² / (18 μ_a) the Stokes relaxation time.
///
/// Valid for Re ≤ 0.3 (a water drop in air up to D ≈ 50 µm). Terminal speed in closed form:
/// v_t = (ρ_p − ρ_a) g D² / (18 μ_a).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stokes;

impl<T: Real> DragLaw<T> for Stokes {
    #[inline(always)]
    fn cd_re(&self, _re: T, _: T) -> (T, T) {
        (lit(24.0), T::zero())
    }

    fn name(&self) -> String {
        "Stokes".into()
    }

    /// Closed form: s = r / (1 + 24 h α).
    #[inline(always)]
    fn implicit_slip_speed(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        r / (T::one() + lit::<T>(24.0) * h * sc.alpha)
    }

    /// Closed form: s/r = 1 / (1 + 24 h α).
    #[inline(always)]
    fn implicit_slip_ratio(&self, _r: T, h: T, sc: &DragScales<T>) -> T {
        T::one() / (T::one() + lit::<T>(24.0) * h * sc.alpha)
    }

    /// Closed form: s = g_eff / (24 α).
    fn terminal_slip_speed(&self, g_eff: T, sc: &DragScales<T>) -> Option<T> {
        Some(g_eff / (lit::<T>(24.0) * sc.alpha))
    }
}

/// Schiller & Naumann (1933): C_d = 24/Re (1 + 0.15 Re^0.687) for Re ≤ 1000, C_d = 0.44 above.
///
/// Valid for a rigid sphere, Re ≤ 1000 (and the constant 0.44 up to Re ≈ 2·10⁵). Reference:
/// Schiller L., Naumann A. (1933) Z. Ver. Dtsch. Ing. 77:318; the form as in OpenFOAM's
/// `SchillerNaumannDragForce` (without its Re < 1 switch to pure Stokes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SchillerNaumann;

impl<T: Real> DragLaw<T> for SchillerNaumann {
    #[inline(always)]
    fn cd_re(&self, re: T, _: T) -> (T, T) {
        if re <= lit(1000.0) {
            let p = re.powf(lit(0.687));
            (
                lit::<T>(24.0) * (T::one() + lit::<T>(0.15) * p),
                lit::<T>(24.0 * 0.15 * 0.687) * p,
            )
        } else {
            (lit::<T>(0.44) * re, lit::<T>(0.44) * re)
        }
    }

    fn name(&self) -> String {
        "Schiller-Naumann".into()
    }
}

/// Clift & Gauvin (1970): C_d = 24/Re (1 + a Re^b) + c / (1 + A Re^(−e)).
///
/// Two published coefficient sets: [`CliftGauvin::classic`] (a = 0.15, b = 0.687, c = 0.42,
/// A = 4.25·10⁴, e = 1.16; Clift R., Gauvin W.H. (1970) Proc. Chemeca 70, 14–28) and
/// [`CliftGauvin::barati`] (a = 0.152, b = 0.677, c = 0.417, A = 5070, e = 0.94, as rendered by
/// Barati et al. (2014) Powder Technol. 257:11–19 and the `fluids` library; its
/// `Clift_Gauvin(200) = 0.7905400398000133`). Valid up to the drag crisis, Re ≲ 2·10⁵.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CliftGauvin<T> {
    a: T,
    b: T,
    c: T,
    big_a: T,
    e: T,
}

impl<T: Real> CliftGauvin<T> {
    /// Clift & Gauvin's (1970) coefficients: a = 0.15, b = 0.687, c = 0.42, A = 4.25·10⁴, e = 1.16.
    pub fn classic() -> Self {
        Self {
            a: lit(0.15),
            b: lit(0.687),
            c: lit(0.42),
            big_a: lit(4.25e4),
            e: lit(1.16),
        }
    }

    /// The form given by Barati et al. (2014): a = 0.152, b = 0.677, c = 0.417, A = 5070, e = 0.94.
    pub fn barati() -> Self {
        Self {
            a: lit(0.152),
            b: lit(0.677),
            c: lit(0.417),
            big_a: lit(5070.0),
            e: lit(0.94),
        }
    }
}

impl<T: Real> DragLaw<T> for CliftGauvin<T> {
    #[inline(always)]
    fn cd_re(&self, re: T, _: T) -> (T, T) {
        let p = re.powf(self.b);
        let q = re.powf(self.e);
        let t1 = lit::<T>(24.0) * (T::one() + self.a * p);
        let h1 = lit::<T>(24.0) * self.a * self.b * p;
        // c Re / (1 + A Re^-e) = c Re q / (q + A), finite at Re = 0.
        let den = q + self.big_a;
        let t2 = self.c * re * q / den;
        let h2 = t2 * (T::one() + self.e * self.big_a / den);
        (t1 + t2, h1 + h2)
    }

    fn name(&self) -> String {
        if to_f64(self.big_a) > 1.0e4 {
            "Clift-Gauvin 1970".into()
        } else {
            "Clift-Gauvin (Barati)".into()
        }
    }
}

/// Morrison (2013): C_d = 24/Re + 2.6 (Re/5)/(1 + (Re/5)^1.52)
/// + 0.411 (Re/263000)^−7.94 / (1 + (Re/263000)^−8) + Re^0.8/461000.
///
/// Valid for Re ≤ 10⁶, including the drag crisis. Reference: Morrison F.A. (2013) *An
/// Introduction to Fluid Mechanics*, Cambridge University Press; `fluids`:
/// `Morrison(200) = 0.767731559965325`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Morrison;

impl<T: Real> DragLaw<T> for Morrison {
    #[inline(always)]
    fn cd_re(&self, re: T, _: T) -> (T, T) {
        // The three powers from one logarithm: x^a = e^{a ln x} (ln Re = −∞ at Re = 0 gives 0,
        // as `powf` does). Relative error of each power ≤ (|a ln x| + 2) ulp, against ≤ 1 ulp
        // for `powf` (|a ln x| ≤ 0.06 · 12.5, 1.52 · 8, 1.8 · 9.3 for Re ≤ 10⁴): one logarithm
        // and three exponentials instead of three powers.
        let l = re.ln();
        let p = re / lit(5.0);
        let p152 = (lit::<T>(1.52) * (l - lit::<T>(5.0f64.ln()))).exp();
        let t2 = lit::<T>(2.6) * re * p / (T::one() + p152);
        let h2 = t2 * (lit::<T>(2.0) - lit::<T>(1.52) * p152 / (T::one() + p152));
        // 0.411 r^-7.94 / (1 + r^-8) = 0.411 r^0.06 / (r^8 + 1): no overflow at small Re.
        let r = re / lit(263000.0);
        let r8 = r.powi(8);
        let r006 = (lit::<T>(0.06) * (l - lit::<T>(263000.0f64.ln()))).exp();
        let t3 = lit::<T>(0.411) * re * r006 / (r8 + T::one());
        let h3 = t3 * (lit::<T>(1.06) - lit::<T>(8.0) * r8 / (r8 + T::one()));
        let t4 = (lit::<T>(1.8) * l).exp() / lit(461000.0);
        let h4 = lit::<T>(1.8) * t4;
        (lit::<T>(24.0) + t2 + t3 + t4, h2 + h3 + h4)
    }

    fn name(&self) -> String {
        "Morrison".into()
    }
}

/// [`Morrison`] (2013) tabulated: C_d·Re by piecewise cubic Hermite interpolation of the exact
/// law's values and slopes (de Boor 1978, ch. IV) on 64 cells per binary octave of Re from
/// 2⁻⁴⁰ to 2⁴⁰ (≈ 9·10⁻¹³ to 1.1·10¹²), so that a loop over drops evaluates it without a
/// logarithm, a power or a branch and vectorises.
///
/// Against the exact formula (test `table::morrison_table_within_its_stated_bound`, at
/// 2·10⁶ points over the whole table and at every node and cell midpoint): for Re ≤ 10⁴, C_d·Re
/// within [`MorrisonTable::MAX_RELATIVE_ERROR`] of the exact value and the slope
/// Re·d(C_d·Re)/dRe within [`MorrisonTable::MAX_SLOPE_ERROR`] · C_d·Re; up to 2⁴⁰, through the
/// drag crisis, within the `_CRISIS` bounds. Below Re = 2⁻⁴⁰ the value is the
/// Stokes limit 24 (the exact law differs from it by < 2·10⁻¹⁵ relative there); above 2⁴⁰, six
/// decades past Morrison's stated range (Re ≤ 10⁶), C_d·Re continues linearly from the last
/// node.
#[derive(Clone, Copy, Default, PartialEq, Eq)]
pub struct MorrisonTable;

/// The table of [`MorrisonTable`], held inline by the law the stepping loop is given.
pub(crate) struct MorrisonCells(LawTable);

/// [`MorrisonTable`]'s table, for direct calls.
static MORRISON_CELLS: LazyLock<MorrisonCells> = LazyLock::new(MorrisonCells::new);
/// The law of [`Drag::spray_default`] as the stepping loop runs it.
pub(crate) static DEFORMED_MORRISON_CELLS: LazyLock<DeformedDrop<MorrisonCells>> =
    LazyLock::new(|| DeformedDrop::new(MorrisonCells::new()));

impl MorrisonCells {
    fn new() -> Self {
        Self(LawTable::new(|re| Morrison.cd_re(re, 0.0), 24.0))
    }

    /// The law of [`Drag::MorrisonTable`] as the stepping loop runs it.
    pub(crate) fn get() -> &'static Self {
        &MORRISON_CELLS
    }
}

impl MorrisonTable {
    /// The largest relative error of C_d·Re against [`Morrison`] for 0 ≤ Re ≤ 10⁴ (every water
    /// drop in air: Re < 4000 at terminal speed).
    pub const MAX_RELATIVE_ERROR: f64 = 1.0e-9;
    /// The largest error of the slope Re·d(C_d·Re)/dRe against [`Morrison`]'s, relative to
    /// C_d·Re, for 0 ≤ Re ≤ 10⁴.
    pub const MAX_SLOPE_ERROR: f64 = 1.0e-7;
    /// As [`MorrisonTable::MAX_RELATIVE_ERROR`] for 0 ≤ Re ≤ 2⁴⁰ (the largest errors are at the
    /// drag crisis, Re ≈ 2.9·10⁵, the law's sharpest feature).
    pub const MAX_RELATIVE_ERROR_CRISIS: f64 = 2.0e-7;
    /// As [`MorrisonTable::MAX_SLOPE_ERROR`] for 0 ≤ Re ≤ 2⁴⁰.
    pub const MAX_SLOPE_ERROR_CRISIS: f64 = 5.0e-5;

    /// The law (its table, 160 kB, is computed once per process from about 10⁴ evaluations of
    /// [`Morrison`]).
    pub fn new() -> Self {
        Self
    }
}

impl std::fmt::Debug for MorrisonTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("MorrisonTable")
    }
}

impl<T: Real> DragLaw<T> for MorrisonCells {
    #[inline(always)]
    fn cd_re(&self, re: T, _: T) -> (T, T) {
        let (c, s) = self.0.eval(to_f64(re));
        (lit(c), lit(s))
    }

    fn name(&self) -> String {
        "Morrison (tabulated)".into()
    }

    #[inline(always)]
    fn lane_newton(&self) -> bool {
        true
    }
}

impl<T: Real> DragLaw<T> for MorrisonTable {
    #[inline(always)]
    fn cd_re(&self, re: T, w: T) -> (T, T) {
        MorrisonCells::get().cd_re(re, w)
    }

    fn name(&self) -> String {
        "Morrison (tabulated)".into()
    }

    #[inline(always)]
    fn lane_newton(&self) -> bool {
        true
    }
}

/// Drag of a drop flattened by the air stream: C_d = C_d,sphere (1 + 2.632 y), after Liu,
/// Mather & Reitz (1993) "Modeling the effects of drop drag and breakup on fuel sprays", SAE
/// 930072, with the steady distortion of the Taylor-analogy model (O'Rourke & Amsden 1987),
/// y = We_r / 12 = We / 24 (We = ρ_a s² D / σ), capped at y = 1 (breakup).
///
/// Valid for falling water drops up to D ≈ 6 mm (y < 1); below 1 mm y < 0.03 and the law is its
/// sphere law. The sphere law is a parameter; [`DeformedDrop::clift_gauvin`] uses
/// [`CliftGauvin::classic`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeformedDrop<L> {
    sphere: L,
}

impl<L> DeformedDrop<L> {
    /// The deformation correction applied on top of the sphere law `sphere`.
    pub fn new(sphere: L) -> Self {
        Self { sphere }
    }

    /// The underlying sphere law.
    pub fn sphere(&self) -> &L {
        &self.sphere
    }
}

impl<T: Real> DeformedDrop<CliftGauvin<T>> {
    /// The correction on top of Clift & Gauvin (1970).
    pub fn clift_gauvin() -> Self {
        Self::new(CliftGauvin::classic())
    }
}

impl<T: Real, L: DragLaw<T> + ?Sized> DragLaw<T> for Box<L> {
    #[inline(always)]
    fn cd_re(&self, re: T, we_per_re2: T) -> (T, T) {
        (**self).cd_re(re, we_per_re2)
    }

    fn name(&self) -> String {
        (**self).name()
    }

    fn implicit_slip_speed(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        (**self).implicit_slip_speed(r, h, sc)
    }

    fn implicit_slip_ratio(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        (**self).implicit_slip_ratio(r, h, sc)
    }

    fn terminal_slip_speed(&self, g_eff: T, sc: &DragScales<T>) -> Option<T> {
        (**self).terminal_slip_speed(g_eff, sc)
    }

    #[inline(always)]
    fn lane_newton(&self) -> bool {
        (**self).lane_newton()
    }
}

impl<T: Real, L: DragLaw<T>> DragLaw<T> for DeformedDrop<L> {
    #[inline(always)]
    fn cd_re(&self, re: T, we_per_re2: T) -> (T, T) {
        let (g, h) = self.sphere.cd_re(re, we_per_re2);
        let y = re * re * we_per_re2 / lit(24.0);
        let k = lit::<T>(2.632);
        if y < T::one() {
            let f = T::one() + k * y;
            (g * f, h * f + g * k * lit(2.0) * y)
        } else {
            let f = T::one() + k;
            (g * f, h * f)
        }
    }

    fn name(&self) -> String {
        format!("deformed drop ({})", self.sphere.name())
    }

    #[inline(always)]
    fn lane_newton(&self) -> bool {
        self.sphere.lane_newton()
    }
}

/// The drag law as a runtime choice. Stepping a [`crate::Spray`] dispatches on it once per step
/// and runs a loop specialised for the law.
///
/// The variants are listed as defined; [`Drag::all`] gives the laws in the order of the
/// evidence, [`Drag::spray_default`] (also `Default`) the recommended one.
#[derive(Clone)]
pub enum Drag<T: Real> {
    /// The paper's constant coefficient C_r.
    Constant(ConstantCr<T>),
    /// C_d = 24/Re.
    Stokes,
    /// Schiller & Naumann (1933).
    SchillerNaumann,
    /// Clift & Gauvin (1970), either coefficient set.
    CliftGauvin(CliftGauvin<T>),
    /// Morrison (2013).
    Morrison,
    /// Morrison (2013) tabulated for speed ([`MorrisonTable`]).
    MorrisonTable,
    /// A sphere law with the flattening correction of Liu et al. (1993).
    Deformed(DeformedDrop<Box<Drag<T>>>),
    /// Any other law (dispatched dynamically).
    Custom(Arc<dyn DragLaw<T>>),
}

impl<T: Real> Default for Drag<T> {
    /// [`Drag::spray_default`].
    fn default() -> Self {
        Self::spray_default()
    }
}

impl<T: Real> std::fmt::Debug for Drag<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Drag({})", self.name())
    }
}

impl<T: Real> Drag<T> {
    /// The paper's constant coefficient C_d = `cr`.
    ///
    /// # Errors
    /// [`DropletError::InvalidParameter`] unless `cr` is finite and > 0.
    pub fn constant(cr: T) -> Result<Self, DropletError> {
        Ok(Self::Constant(ConstantCr::new(cr)?))
    }

    /// Every built-in law (the constant one with C_r = `cr`), for comparison tables, in the
    /// order of their largest error against Gunn & Kinzer (1949) over 0.078–5.8 mm (see the
    /// [module](self) docs): deformed Morrison (7.9 %), deformed Clift–Gauvin (Barati, 10.7 %),
    /// Schiller–Naumann (30 %), Morrison (36 %), Clift–Gauvin Barati (38 %) and classic (39 %),
    /// the constant C_r (670 % for 0.44), Stokes.
    ///
    /// # Errors
    /// As [`Drag::constant`].
    pub fn all(cr: T) -> Result<Vec<Self>, DropletError> {
        Ok(vec![
            Self::spray_default(),
            Self::deformed(Self::CliftGauvin(CliftGauvin::barati())),
            Self::SchillerNaumann,
            Self::Morrison,
            Self::CliftGauvin(CliftGauvin::barati()),
            Self::CliftGauvin(CliftGauvin::classic()),
            Self::constant(cr)?,
            Self::Stokes,
        ])
    }

    /// The recommended law for spray drops: Morrison (2013) with the flattening correction of
    /// [`DeformedDrop`]. Against Gunn & Kinzer (1949) it is within 3.6 % for D ≤ 1 mm and
    /// 7.9 % over 0.078–5.8 mm, the smallest worst-case error of the built-in laws (the next,
    /// deformed Clift–Gauvin, misses by 10.7 % at 0.078 mm; every rigid-sphere law by 30–39 % at
    /// 5.8 mm). The sphere law is [`MorrisonTable`] (within 1.4·10⁻¹⁰ of [`Morrison`] for
    /// Re ≤ 10⁴), whose loop vectorises, and with the exponential midpoint the drag-implicit half
    /// step of this law is itself looked up in a table per step size (C* within 10⁻⁵ of the
    /// exact solve; drops outside it, or in air with a local density, take the Newton path):
    /// 11× the rate of the exact deformed Morrison law and 0.58 of the constant law's
    /// (`docs/droplet.md`, drag-law table, criterion group `drag_laws`). Also [`Drag::default`].
    pub fn spray_default() -> Self {
        Self::deformed(Self::MorrisonTable)
    }

    /// The sphere law `sphere` with the flattening correction of [`DeformedDrop`].
    pub fn deformed(sphere: Drag<T>) -> Self {
        Self::Deformed(DeformedDrop::new(Box::new(sphere)))
    }
}

macro_rules! dispatch {
    ($self:expr, $law:ident => $e:expr) => {
        match $self {
            $crate::drag::Drag::Constant($law) => $e,
            $crate::drag::Drag::Stokes => {
                let $law = &$crate::drag::Stokes;
                $e
            }
            $crate::drag::Drag::SchillerNaumann => {
                let $law = &$crate::drag::SchillerNaumann;
                $e
            }
            $crate::drag::Drag::CliftGauvin($law) => $e,
            $crate::drag::Drag::Morrison => {
                let $law = &$crate::drag::Morrison;
                $e
            }
            $crate::drag::Drag::MorrisonTable => {
                let $law = $crate::drag::MorrisonCells::get();
                $e
            }
            // The deformed-drop law over a built-in sphere law runs a loop specialised for the
            // pair (the same arithmetic as through the boxed `Drag`, without a dispatch per
            // drag evaluation).
            $crate::drag::Drag::Deformed(deformed) => match &**deformed.sphere() {
                $crate::drag::Drag::Morrison => {
                    let $law = &$crate::drag::DeformedDrop::new($crate::drag::Morrison);
                    $e
                }
                $crate::drag::Drag::MorrisonTable => {
                    let $law = &*$crate::drag::DEFORMED_MORRISON_CELLS;
                    $e
                }
                $crate::drag::Drag::CliftGauvin(cg) => {
                    let $law = &$crate::drag::DeformedDrop::new(*cg);
                    $e
                }
                _ => {
                    let $law = deformed;
                    $e
                }
            },
            $crate::drag::Drag::Custom($law) => {
                let $law = &**$law;
                $e
            }
        }
    };
}
pub(crate) use dispatch;

impl<T: Real> DragLaw<T> for Drag<T> {
    fn cd_re(&self, re: T, we_per_re2: T) -> (T, T) {
        dispatch!(self, l => l.cd_re(re, we_per_re2))
    }

    fn name(&self) -> String {
        dispatch!(self, l => DragLaw::<T>::name(l))
    }

    fn implicit_slip_speed(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        dispatch!(self, l => l.implicit_slip_speed(r, h, sc))
    }

    fn implicit_slip_ratio(&self, r: T, h: T, sc: &DragScales<T>) -> T {
        dispatch!(self, l => l.implicit_slip_ratio(r, h, sc))
    }

    fn terminal_slip_speed(&self, g_eff: T, sc: &DragScales<T>) -> Option<T> {
        dispatch!(self, l => l.terminal_slip_speed(g_eff, sc))
    }

    fn lane_newton(&self) -> bool {
        dispatch!(self, l => DragLaw::<T>::lane_newton(l))
    }
}
