//! The contact constraints of MATH §5 (WAITR Lemma 4 / Lemma 8) per time
//! interval, as functions of `k` that bound `h_sep`, `h_slip`, `h_tip` from
//! above for every wrench in the interval's enclosure.
//!
//! Each wrench component `w` of the enclosure is split into its `k`-only
//! polynomial `P(k)` (centre included) and a radius `R` that bounds every
//! other monomial and the remainder (`|x^α| ≤ 1`), so `w ∈ [P(k) − R, P(k) + R]`
//! for the plan `k`. With `μ = inf μ_s`, `ρ = inf` patch radius, margin `m > 0`:
//!
//! `h_sep = −(P_z − R_z) + m`,
//! `h_slip = (|P_x| + R_x)² + (|P_y| + R_y)² − μ² max(0, P_z − R_z)²`,
//! `h_tip = (|P_nx| + R_nx)² + (|P_ny| + R_ny)² − ρ² max(0, P_z − R_z)²`
//! (`n̂ × n = (−n_y, n_x, 0)` for `n̂ = z`). The optimiser evaluates these in
//! floating point (cheap: a few small polynomials); [`ContactConstraint::sound_upper`]
//! re-evaluates them in interval arithmetic for the accepted `k`.
//! Proof: `proofs/contact_constraints.md`.

use crate::interval::round::add_up;
use crate::interval::Interval;
use crate::pz::Pz;
use crate::reach::IntervalReach;

/// A polynomial in `k`: `c + Σ g Π k_j^e`. The monomials are stored flat
/// (factors of term `t` at `factors[starts[t]..starts[t + 1]]`), since the
/// optimiser walks every term of every constraint at each evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct KPoly {
    pub constant: f64,
    coeffs: Vec<f64>,
    starts: Vec<u32>,
    factors: Vec<(u16, u8)>,
}

/// Powers `k_j^e` for `e ≤ PowTable::DEGREE`, computed once per `k` and
/// shared by every polynomial evaluated there (higher powers fall back to
/// `powi`). Floating point, for the optimiser only.
#[derive(Clone, Debug)]
pub struct PowTable {
    k: Vec<f64>,
    table: Vec<f64>,
}

impl PowTable {
    pub const DEGREE: usize = 12;

    pub fn new(k: &[f64]) -> Self {
        let d = Self::DEGREE + 1;
        // One slot more than the powers: a 1.0 at `one_slot`, which
        // `KPolys` multiplies by to pad short terms.
        let mut table = vec![1.0; Self::one_slot(k.len()) as usize + 1];
        for (j, &x) in k.iter().enumerate() {
            for e in 1..d {
                table[j * d + e] = table[j * d + e - 1] * x;
            }
        }
        PowTable { k: k.to_vec(), table }
    }

    /// The slot of the trailing 1.0 in a table of `n` parameters.
    fn one_slot(n: usize) -> u32 {
        (n * (Self::DEGREE + 1)) as u32
    }

    /// The slot of `k_j^e` in the table, if `e ≤ DEGREE`.
    fn slot(j: usize, e: u8) -> Option<u32> {
        ((e as usize) <= Self::DEGREE).then(|| (j * (Self::DEGREE + 1) + e as usize) as u32)
    }

    /// `Π k_j^e` over `factors`: `1.0`, then times each power in factor
    /// order. Every polynomial in `k` forms its monomials here, so a shared
    /// monomial has the same float wherever it is evaluated.
    #[inline]
    pub fn monomial(&self, factors: &[(u16, u8)]) -> f64 {
        let mut prod = 1.0;
        for &(j, e) in factors {
            prod *= self.pow(j as usize, e);
        }
        prod
    }

    #[inline]
    pub fn pow(&self, j: usize, e: u8) -> f64 {
        let e = e as usize;
        if e <= Self::DEGREE {
            self.table[j * (Self::DEGREE + 1) + e]
        } else {
            self.k[j].powi(e as i32)
        }
    }

    #[inline]
    fn pow_minus_one(&self, j: usize, e: u8) -> f64 {
        if e == 0 {
            0.0
        } else {
            self.pow(j, e - 1)
        }
    }
}

impl KPoly {
    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        KPoly { constant: c, coeffs: Vec::new(), starts: vec![0], factors: Vec::new() }
    }

    /// Add the term `g Π k_j^e` (factors as `(j, e)`, each `j` at most once).
    ///
    /// # Panics
    /// If a joint index does not fit in 16 bits.
    #[track_caller]
    pub fn push_term(&mut self, monomial: &[(usize, u8)], g: f64) {
        self.factors.extend(monomial.iter().map(|&(j, e)| (u16::try_from(j).expect("KPoly: joint index above 65535"), e)));
        self.coeffs.push(g);
        self.starts.push(self.factors.len() as u32);
    }

    /// Number of terms (the constant not counted).
    pub fn len(&self) -> usize {
        self.coeffs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// The terms as (factors, coefficient).
    pub fn terms(&self) -> impl Iterator<Item = (&[(u16, u8)], f64)> + '_ {
        self.coeffs.iter().enumerate().map(|(t, &g)| (&self.factors[self.starts[t] as usize..self.starts[t + 1] as usize], g))
    }

    pub fn eval(&self, k: &[f64]) -> f64 {
        self.eval_pw(&PowTable::new(k))
    }

    /// Value at the `k` of the power table.
    pub fn eval_pw(&self, pw: &PowTable) -> f64 {
        // Plain loops over the flat storage (the same products in the same
        // order as `Π pow`, so the same floats as the iterator form).
        let mut acc = self.constant;
        let mut start = 0usize;
        for (t, &g) in self.coeffs.iter().enumerate() {
            let end = self.starts[t + 1] as usize;
            acc += g * pw.monomial(&self.factors[start..end]);
            start = end;
        }
        acc
    }

    /// Value and gradient.
    pub fn eval_grad(&self, k: &[f64], grad: &mut [f64]) -> f64 {
        self.eval_grad_pw(&PowTable::new(k), grad)
    }

    /// Value and gradient at the table's `k`.
    pub fn eval_grad_pw(&self, pw: &PowTable, grad: &mut [f64]) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        self.add_grad_pw(pw, 1.0, grad);
        self.eval_pw(pw)
    }

    /// `grad += scale · ∇P(k)` (no allocation).
    pub fn add_grad(&self, k: &[f64], scale: f64, grad: &mut [f64]) {
        self.add_grad_pw(&PowTable::new(k), scale, grad)
    }

    /// `grad += scale · ∇P` at the table's `k`.
    pub fn add_grad_pw(&self, pw: &PowTable, scale: f64, grad: &mut [f64]) {
        // Each factor's power looked up once per term (not once per partial);
        // on the stack unless a term has more than 16 factors.
        let mut stack = [0.0f64; 16];
        let mut heap = Vec::new();
        for (m, g) in self.terms() {
            let pows: &mut [f64] = if m.len() <= stack.len() {
                &mut stack[..m.len()]
            } else {
                heap.resize(m.len(), 0.0);
                &mut heap[..]
            };
            for (o, &(jo, eo)) in m.iter().enumerate() {
                pows[o] = pw.pow(jo as usize, eo);
            }
            for (d, &(jd, ed)) in m.iter().enumerate() {
                let mut f = scale * g * ed as f64 * pw.pow_minus_one(jd as usize, ed);
                for (o, &p) in pows.iter().enumerate() {
                    if o != d {
                        f *= p;
                    }
                }
                grad[jd as usize] += f;
            }
        }
    }

    /// Enclosure of the value over all of `k ∈ [−1, 1]^n` (`|k^α| ≤ 1`).
    pub fn range(&self) -> Interval {
        let r = self.coeffs.iter().fold(0.0, |acc, g| add_up(acc, g.abs()));
        Interval::centered(self.constant, r)
    }

    /// Rigorous enclosure of the value at `k` (interval arithmetic).
    pub fn eval_interval(&self, k: &[f64]) -> Interval {
        self.terms().fold(Interval::point(self.constant), |acc, (m, g)| {
            acc + m.iter().fold(Interval::point(g), |p, &(j, e)| p * Interval::point(k[j as usize]).powi(e as u32))
        })
    }
}

/// The factors `(j, e)` of a monomial that involves only trajectory
/// parameters `k_j` with `j < n_joints` (a term of a sliced polynomial), or
/// `None` for any other monomial.
pub fn k_factors(mono: &[(crate::pz::IndetId, u8)], n_joints: usize) -> Option<Vec<(usize, u8)>> {
    mono.iter().all(|(v, _)| v.is_k() && (v.index() as usize) < n_joints).then(|| mono.iter().map(|&(v, e)| (v.index() as usize, e)).collect())
}

/// [`k_factors`] of monomial `i` of `pz`, written into `out` (cleared
/// first) without collecting the monomial into a vector of its own: `false`
/// where `k_factors` gives `None` (then `out` holds a prefix, unused).
pub fn k_factors_into<const N: usize>(pz: &Pz<N>, i: usize, n_joints: usize, out: &mut Vec<(usize, u8)>) -> bool {
    out.clear();
    pz.all_factors(i, |v, e| {
        let k = v.is_k() && (v.index() as usize) < n_joints;
        if k {
            out.push((v.index() as usize, e));
        }
        k
    })
}

/// `C` polynomials in `k` sliced from one PZ, over their shared monomials:
/// each monomial's product of powers is formed once and added to every
/// polynomial that has the term. Each value is the same float as its own
/// [`KPoly::eval_pw`] (the same products, added in the same order).
#[derive(Clone, Debug, PartialEq)]
pub struct KPolys<const C: usize> {
    constant: [f64; C],
    coeffs: Vec<[f64; C]>,
    /// Bit `c`: polynomial `c` has the term.
    present: Vec<u8>,
    starts: Vec<u32>,
    factors: Vec<(u16, u8)>,
    /// Per term, the power-table slots of its factors, padded to four with
    /// the table's trailing 1.0 (`x · 1.0 = x` exactly, so the product is
    /// the same float): a loop of fixed length, which the processor predicts.
    /// With the number of parameters they were made for (a table of another
    /// length takes the general loop); `None` if some term has more than
    /// four factors or a power beyond the table.
    short_slots: Option<(usize, Vec<[u32; 4]>)>,
}

impl<const C: usize> KPolys<C> {
    /// The polynomials `polys`, each sliced from component `c` of `pz` (its
    /// terms a subsequence of the PZ's `k`-only monomials, in order), merged
    /// monomial by monomial.
    ///
    /// # Panics
    /// If some polynomial has a term that is not one of `pz`'s `k`-only
    /// monomials in order (it was not sliced from `pz`), or `C > 8`.
    #[track_caller]
    pub fn gather<const N: usize>(pz: &Pz<N>, n_joints: usize, polys: [&KPoly; C]) -> Self {
        assert!(C <= 8, "KPolys: at most 8 polynomials");
        let mut out = KPolys { constant: polys.map(|p| p.constant), coeffs: Vec::new(), present: Vec::new(), starts: vec![0], factors: Vec::new(), short_slots: None };
        let mut next = [0usize; C];
        let (mut wide, mut m) = (Vec::new(), Vec::<(u16, u8)>::new());
        for i in 0..pz.len() {
            if !k_factors_into(pz, i, n_joints, &mut wide) {
                continue;
            }
            m.clear();
            m.extend(wide.iter().map(|&(j, e)| (j as u16, e)));
            let (mut bits, mut g) = (0u8, [0.0; C]);
            for c in 0..C {
                let p = polys[c];
                let t = next[c];
                if t < p.len() && p.factors[p.starts[t] as usize..p.starts[t + 1] as usize] == m[..] {
                    bits |= 1 << c;
                    g[c] = p.coeffs[t];
                    next[c] += 1;
                }
            }
            if bits != 0 {
                out.factors.extend_from_slice(&m);
                out.coeffs.push(g);
                out.present.push(bits);
                out.starts.push(out.factors.len() as u32);
            }
        }
        assert!((0..C).all(|c| next[c] == polys[c].len()), "KPolys::gather: a polynomial was not sliced from this PZ");
        let one = PowTable::one_slot(n_joints);
        out.short_slots = (0..out.coeffs.len())
            .map(|t| {
                let m = &out.factors[out.starts[t] as usize..out.starts[t + 1] as usize];
                let mut slots = [one; 4];
                for (slot, &(j, e)) in slots.iter_mut().zip(m) {
                    *slot = PowTable::slot(j as usize, e)?;
                }
                (m.len() <= 4).then_some(slots)
            })
            .collect::<Option<Vec<_>>>()
            .map(|slots| (n_joints, slots));
        out
    }

    /// Does [`KPolys::eval_pw`] take the padded loop for a table of
    /// `n_joints` parameters (every term has at most four factors)?
    pub fn is_padded(&self, n_joints: usize) -> bool {
        self.short_slots.as_ref().is_some_and(|(n, _)| *n == n_joints)
    }

    /// The same polynomials evaluated term by term only (the loop for terms
    /// of more than four factors), for comparing the two loops.
    pub fn unpadded(&self) -> Self {
        KPolys { short_slots: None, ..self.clone() }
    }

    /// The `C` values at the `k` of the power table.
    pub fn eval_pw(&self, pw: &PowTable) -> [f64; C] {
        match &self.short_slots {
            Some((n, slots)) if *n == pw.k.len() => self.eval_short(pw, slots),
            _ => self.eval_general(pw),
        }
    }

    /// [`KPolys::eval_pw`] over padded slots, with the same floats: each
    /// product is `((((1 · p₁) · p₂) · p₃) · p₄)` with the missing factors
    /// 1.0, and a polynomial without the term adds `−0.0`, which leaves
    /// every float as it is (`+0 + −0 = +0` in round-to-nearest), instead of
    /// branching on the term's presence (test
    /// `shared_monomial_values_equal_each_polynomial_bit_for_bit`).
    fn eval_short(&self, pw: &PowTable, slots: &[[u32; 4]]) -> [f64; C] {
        let table = &pw.table;
        let mut acc = self.constant;
        for ((g, &bits), s) in self.coeffs.iter().zip(&self.present).zip(slots) {
            let prod = 1.0 * table[s[0] as usize] * table[s[1] as usize] * table[s[2] as usize] * table[s[3] as usize];
            for c in 0..C {
                let keep = 0u64.wrapping_sub(((bits >> c) & 1) as u64);
                let term = (g[c] * prod).to_bits() & keep | !keep & (1 << 63);
                acc[c] += f64::from_bits(term);
            }
        }
        acc
    }

    /// [`KPolys::eval_pw`] term by term, for any term.
    fn eval_general(&self, pw: &PowTable) -> [f64; C] {
        let mut acc = self.constant;
        let mut start = 0usize;
        for (t, g) in self.coeffs.iter().enumerate() {
            let end = self.starts[t + 1] as usize;
            let prod = pw.monomial(&self.factors[start..end]);
            let bits = self.present[t];
            for c in 0..C {
                if bits & (1 << c) != 0 {
                    acc[c] += g[c] * prod;
                }
            }
            start = end;
        }
        acc
    }
}

/// `k`-only terms smaller than this (in the component's unit: N, N·m, rad,
/// rad/s or m) are folded into the radius rather than kept in `P(k)`;
/// measured on a planning iteration, it removes half of the terms for a
/// widening below 2·10⁻⁵.
pub const FOLD_BELOW: f64 = 1e-6;

/// One wrench component as `P(k) ± R`.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub poly: KPoly,
    pub radius: f64,
}

impl Component {
    /// Split component `c` of a PZ.
    ///
    /// Tracking errors are bounded in the 2-norm, not only per joint: with
    /// `‖r‖ ≤ ε`, `‖e‖₂ ≤ ε/K_r`, `‖ė‖₂ ≤ 2ε` and the acceleration deviation
    /// vector has 2-norm at most its bound, so each group of tracking
    /// indeterminates (`x_ep`, `x_ev`, `x_ea` over the joints) ranges over the
    /// unit ball, a subset of the box. Monomials linear in one tracking
    /// indeterminate and free of all others therefore contribute
    /// `‖g_group‖₂` instead of `Σ|g|`; everything else contributes `|g|`.
    pub fn from_pz<const N: usize>(p: &Pz<N>, c: usize, n_joints: usize) -> Component {
        Component::from_roles(p, c, &Roles::of(p, n_joints))
    }

    /// [`Component::from_pz`] with the monomials' roles found beforehand
    /// (they are the same for every component of `p`).
    pub fn from_roles<const N: usize>(p: &Pz<N>, c: usize, roles: &Roles) -> Component {
        assert_eq!(roles.roles.len(), p.len(), "Component::from_roles: roles of another PZ");
        let mut poly = KPoly::constant(p.center()[c]);
        let mut radius = p.remainder()[c];
        let mut ball_sq = [0.0f64; 3];
        for (i, role) in roles.roles.iter().enumerate() {
            let g = p.coeff(i)[c];
            if g == 0.0 {
                continue;
            }
            match *role {
                Role::K { start, end } => {
                    // Tiny k-terms go to the radius (`|k^α| ≤ 1`): the optimiser
                    // evaluates far fewer terms for a negligible widening.
                    if g.abs() < FOLD_BELOW {
                        radius = add_up(radius, g.abs());
                    } else {
                        poly.push_term(&roles.factors[start as usize..end as usize], g);
                    }
                }
                Role::Ball(gi) => ball_sq[gi] = add_up(ball_sq[gi], crate::interval::round::mul_up(g.abs(), g.abs())),
                Role::Other => radius = add_up(radius, g.abs()),
            }
        }
        for b in ball_sq {
            radius = add_up(radius, crate::interval::round::sqrt_up(b));
        }
        Component { poly, radius }
    }
}

/// How one monomial enters a [`Component`]: a term of `P(k)` (its `k`
/// factors), a term of one tracking group's 2-norm, or the radius.
#[derive(Clone, Copy, Debug)]
enum Role {
    K { start: u32, end: u32 },
    Ball(usize),
    Other,
}

/// The roles of a PZ's monomials, shared by all its components.
#[derive(Clone, Debug)]
pub struct Roles {
    roles: Vec<Role>,
    factors: Vec<(usize, u8)>,
}

impl Roles {
    pub fn of<const N: usize>(p: &Pz<N>, n_joints: usize) -> Roles {
        use crate::pz::IndetKind;
        let mut factors = Vec::new();
        let mut mono = Vec::new();
        let roles = (0..p.len())
            .map(|i| {
                if k_factors_into(p, i, n_joints, &mut mono) {
                    let start = factors.len() as u32;
                    factors.extend_from_slice(&mono);
                    return Role::K { start, end: factors.len() as u32 };
                }
                // Linear in one tracking indeterminate and free of all others?
                let (mut count, mut first) = (0, None);
                p.all_factors(i, |v, e| {
                    count += 1;
                    first = Some((v, e));
                    count < 2
                });
                let group = match (count, first) {
                    (1, Some((v, 1))) => match v.kind() {
                        IndetKind::TrackingPos => Some(0),
                        IndetKind::TrackingVel => Some(1),
                        IndetKind::TrackingAcc => Some(2),
                        _ => None,
                    },
                    _ => None,
                };
                group.map_or(Role::Other, Role::Ball)
            })
            .collect();
        Roles { roles, factors }
    }
}

/// Which contact condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactKind {
    Separation,
    Slip,
    Tip,
}

/// The three contact constraints of one time interval.
#[derive(Clone, Debug)]
pub struct ContactConstraint {
    pub interval: usize,
    pub t: Interval,
    /// Force x, y, z and moment x, y.
    pub fx: Component,
    pub fy: Component,
    pub fz: Component,
    pub nx: Component,
    pub ny: Component,
    /// `fx, fy, fz` and `nx, ny` over their shared monomials (the optimiser's
    /// values; the same floats as the components').
    force_terms: KPolys<3>,
    moment_terms: KPolys<2>,
    pub mu: f64,
    pub patch_radius: f64,
    pub margin: f64,
}

/// Values (or gradients) of the three constraints.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ContactValues {
    pub sep: f64,
    pub slip: f64,
    pub tip: f64,
}

impl ContactConstraint {
    /// # Panics
    /// Unless `μ ≥ 0`, the patch radius `≥ 0` and the margin `> 0` (the squared
    /// slip and tip conditions are meaningful only with `f_z > 0`), or if `r`
    /// was computed without the contact wrench.
    #[track_caller]
    pub fn new(r: &IntervalReach, n_joints: usize, mu: f64, patch_radius: f64, margin: f64) -> Self {
        assert!(mu >= 0.0 && patch_radius >= 0.0 && margin > 0.0, "ContactConstraint::new: mu {mu}, radius {patch_radius}, margin {margin}");
        let w = r.wrench();
        let (force_roles, moment_roles) = (Roles::of(&w.force, n_joints), Roles::of(&w.moment, n_joints));
        let (fx, fy, fz) = (Component::from_roles(&w.force, 0, &force_roles), Component::from_roles(&w.force, 1, &force_roles), Component::from_roles(&w.force, 2, &force_roles));
        let (nx, ny) = (Component::from_roles(&w.moment, 0, &moment_roles), Component::from_roles(&w.moment, 1, &moment_roles));
        let force_terms = KPolys::gather(&w.force, n_joints, [&fx.poly, &fy.poly, &fz.poly]);
        let moment_terms = KPolys::gather(&w.moment, n_joints, [&nx.poly, &ny.poly]);
        ContactConstraint {
            interval: r.index,
            t: r.t,
            fx,
            fy,
            fz,
            nx,
            ny,
            force_terms,
            moment_terms,
            mu,
            patch_radius,
            margin,
        }
    }

    /// Values and gradients (floating point, for the optimiser).
    pub fn eval(&self, k: &[f64], grad: Option<&mut [Vec<f64>; 3]>) -> ContactValues {
        self.eval_pw(&PowTable::new(k), grad)
    }

    /// `P(k)` of `fx, fy, fz, nx, ny` at the table's `k`, over shared
    /// monomials: the same floats as each component's `poly.eval_pw`.
    pub fn component_values(&self, pw: &PowTable) -> [f64; 5] {
        let (f, m) = (self.force_terms.eval_pw(pw), self.moment_terms.eval_pw(pw));
        [f[0], f[1], f[2], m[0], m[1]]
    }

    /// Do both of its shared-monomial sets take the padded loop (see
    /// [`KPolys::is_padded`])?
    pub fn is_padded(&self, n_joints: usize) -> bool {
        self.force_terms.is_padded(n_joints) && self.moment_terms.is_padded(n_joints)
    }

    /// [`ContactConstraint::eval`] at the `k` of a power table shared by
    /// every constraint evaluated there; gradients only when asked for.
    pub fn eval_pw(&self, pw: &PowTable, grad: Option<&mut [Vec<f64>; 3]>) -> ContactValues {
        self.eval_pw_rows(pw, grad, [true; 3])
    }

    /// [`ContactConstraint::eval_pw`] with the gradients of only the rows
    /// `want` flags (separation, slip, tip) written: a component's gradient
    /// is formed only if a wanted row uses it (separation `f_z`; slip `f_x`,
    /// `f_y`, `f_z`; tip `n_x`, `n_y`, `f_z`), so the wanted rows are the
    /// same floats. The other rows of `grad` are left as they were.
    pub fn eval_pw_rows(&self, pw: &PowTable, grad: Option<&mut [Vec<f64>; 3]>, want: [bool; 3]) -> ContactValues {
        let n = pw.k.len();
        let comps = [&self.fx, &self.fy, &self.fz, &self.nx, &self.ny];
        let v = self.component_values(pw);
        let sq_up = |c: usize| -> (f64, f64) {
            // (|P| + R)² and its derivative factor 2(|P| + R) sign(P).
            let a = v[c].abs() + comps[c].radius;
            (a * a, 2.0 * a * v[c].signum())
        };
        let lower_z = v[2] - self.fz.radius;
        let (z2, dz2) = if lower_z > 0.0 { (lower_z * lower_z, 2.0 * lower_z) } else { (0.0, 0.0) };
        let (x2, dx2) = sq_up(0);
        let (y2, dy2) = sq_up(1);
        let (nx2, dnx2) = sq_up(3);
        let (ny2, dny2) = sq_up(4);
        let (mu2, r2) = (self.mu * self.mu, self.patch_radius * self.patch_radius);
        if let Some(out) = grad {
            // The five components' gradients, on the stack for arms of up
            // to 16 joints.
            let mut stack = [0.0f64; 5 * 16];
            let mut heap = Vec::new();
            let g: &mut [f64] = if n <= 16 {
                &mut stack[..5 * n]
            } else {
                heap.resize(5 * n, 0.0);
                &mut heap
            };
            let used = [want[1], want[1], want.iter().any(|&w| w), want[2], want[2]];
            for (c, gc) in g.chunks_exact_mut(n).enumerate().filter(|(c, _)| used[*c]) {
                comps[c].poly.add_grad_pw(pw, 1.0, gc);
            }
            let gc = |c: usize, j: usize| g[c * n + j];
            for j in 0..n {
                if want[0] {
                    out[0][j] = -gc(2, j);
                }
                if want[1] {
                    out[1][j] = dx2 * gc(0, j) + dy2 * gc(1, j) - mu2 * dz2 * gc(2, j);
                }
                if want[2] {
                    out[2][j] = dnx2 * gc(3, j) + dny2 * gc(4, j) - r2 * dz2 * gc(2, j);
                }
            }
        }
        ContactValues { sep: -lower_z + self.margin, slip: x2 + y2 - mu2 * z2, tip: nx2 + ny2 - r2 * z2 }
    }

    /// Rigorous upper bounds of the three constraints at `k`.
    ///
    /// # Panics
    /// If some `k_j` is outside `[−1, 1]` (the enclosure says nothing there).
    #[track_caller]
    pub fn sound_upper(&self, k: &[f64]) -> ContactValues {
        assert!(k.iter().all(|x| (-1.0..=1.0).contains(x)), "sound_upper: k outside [-1, 1]");
        self.upper_from(|c| c.poly.eval_interval(k) + Interval::new(-c.radius, c.radius).unwrap())
    }

    /// Rigorous upper bounds of the three constraints over every `k` of
    /// `[−1, 1]^n` at once (a constraint below zero here can never be active).
    pub fn upper_over_all_k(&self) -> ContactValues {
        self.upper_from(|c| c.poly.range() + Interval::new(-c.radius, c.radius).unwrap())
    }

    fn upper_from(&self, comp: impl Fn(&Component) -> Interval) -> ContactValues {
        let (fx, fy, fz, nx, ny) = (comp(&self.fx), comp(&self.fy), comp(&self.fz), comp(&self.nx), comp(&self.ny));
        // inf f_z² over f_z ≥ lo is max(0, lo)².
        let z2_lo = Interval::point(fz.lo().max(0.0)).sqr();
        let mu2 = Interval::point(self.mu).sqr();
        let r2 = Interval::point(self.patch_radius).sqr();
        let sep = (Interval::point(self.margin) - fz).hi();
        let slip = (fx.sqr() + fy.sqr() - mu2 * z2_lo).hi();
        let tip = (nx.sqr() + ny.sqr() - r2 * z2_lo).hi();
        ContactValues { sep, slip, tip }
    }
}
