//! A long band factored and solved in two halves that meet at a separator, on two threads.
//!
//! Rows `m .. m + w` of the band order separate it when no entry couples a row or column
//! before `m` with one after `m + w` (in the envelope: `j + max(l_len[j], u_row[j]) < m + w`
//! for every `j < m`; a chain of elements has such a separator of one node's unknowns).
//! Ordered `[B₁, reversed B₂, S]` the matrix is a bordered block diagonal one,
//!
//! ```text
//! ⎡ A₁   0    A₁ₛ ⎤
//! ⎢ 0    A₂   A₂ₛ ⎥,   S = Aₛₛ − Aₛ₁ A₁⁻¹ A₁ₛ − Aₛ₂ A₂⁻¹ A₂ₛ,
//! ⎣ Aₛ₁  Aₛ₂  Aₛₛ ⎦
//! ```
//!
//! whose unpivoted LU eliminates `B₁` and `B₂` independently (one level of nested
//! dissection: George 1973; for a band, factoring from both ends towards the middle). Each
//! half is itself a band: `B₁` with `S` after it is the head `0 .. m + w` of the band,
//! reversed `B₂` with `S` after it is its tail in reverse order, the transposed band. Each
//! half's band LU stops before its separator rows ([`Band::pivots`]); what it leaves in the
//! separator's block is its part of `S` (`Aₛₛ` is assembled in the first half only), and `S`
//! (`w × w`) is factored densely with partial pivoting. The two halves are factored, and
//! swept in each solve, on the calling thread and a helper: the solves of a long beam stream
//! their factors from memory, and two cores stream twice as much.
//!
//! Whether a band is split depends on its size only ([`SPLIT_MIN`]), not on the threads, so
//! one thread and two give the same bits.

use super::{cells, Band, BandFactors, Breakdown, Envelope, Sweep, PIVOT_FLOOR};
use crate::radau::linsys::Entry;
use crate::worker::Helper;
use faer::c64;

/// The fewest unknowns of a band that is split: about 250 cubic beam elements, from where
/// the element loops of a beam take a helper thread too (`PARALLEL_ELEMENTS`).
pub(super) const SPLIT_MIN: usize = 4096;

/// The widest separator: the dense LU of `S` costs `w³/3`.
const MAX_SEPARATOR: usize = 48;

/// The two halves of a split band (module documentation).
#[derive(Debug)]
pub(super) struct Split {
    n: usize,
    /// The separator: rows `m .. m + w` of the band order.
    pub(super) m: usize,
    pub(super) w: usize,
    /// The head `0 .. m + w` of the band (pivots `0 .. m`), and its tail `n − 1, …, m` in
    /// reverse order (pivots: the `n − m − w` rows after the separator) without the
    /// separator's own block.
    halves: [Band; 2],
}

/// The factors of a split band: its halves', and the dense LU of the separator's `S`.
#[derive(Debug, Default)]
pub(crate) struct SplitFactors<T> {
    halves: [BandFactors<T>; 2],
    /// The unknowns of the first and the second half in their orders, real and imaginary
    /// parts.
    head: (Vec<f64>, Vec<f64>),
    tail: (Vec<f64>, Vec<f64>),
    schur: Dense<T>,
}

/// Runs `a` here and `b` on `helper` (both here without one).
fn pair<A, B: Send>(
    helper: Option<&mut Helper>,
    a: impl FnOnce() -> A,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    match helper {
        Some(h) => {
            let mut rb = None;
            let ra = h.join(a, || rb = Some(b()));
            match rb {
                Some(rb) => (ra, rb),
                // `join` returns after `b` has run (its panic is resumed in `join`)
                None => unreachable!("the helper's half did not run"),
            }
        }
        None => {
            let ra = a();
            (ra, b())
        }
    }
}

impl Split {
    /// The most balanced of the narrowest separators in the middle half of `band`, if one is
    /// at most [`MAX_SEPARATOR`] wide; `(col_ptr, row_idx)` is the band's pattern, `inv` its
    /// order.
    pub(super) fn of(
        band: &Band,
        col_ptr: &[usize],
        row_idx: &[usize],
        inv: &[usize],
    ) -> Option<Self> {
        let n = band.n;
        // before m: the last row or column coupled to a row or column before m
        let mut reach: usize = 0;
        let mut best: Option<(usize, usize)> = None;
        let key = |(m, w): (usize, usize)| (w, (2 * m + w).abs_diff(n));
        for m in 0..3 * n / 4 {
            if m >= n / 4 {
                let w = (reach + 1).saturating_sub(m).max(1);
                if best.is_none_or(|b| key((m, w)) < key(b)) {
                    best = Some((m, w));
                }
            }
            reach = reach.max(m + band.l_len[m].max(band.u_row[m]));
        }
        let (m, w) = best?;
        if w > MAX_SEPARATOR {
            return None;
        }
        let (mut first, mut second) = (Vec::new(), Vec::new());
        let (mut take1, mut take2) = (Vec::new(), Vec::new());
        for (e, (i, j)) in cells(col_ptr, row_idx, inv).enumerate() {
            if i < m + w && j < m + w {
                first.push((i, j));
                take1.push(e);
            } else if i >= m && j >= m {
                second.push((n - 1 - i, n - 1 - j));
                take2.push(e);
            } else {
                return None;
            }
        }
        let half = |size: usize, pivots: usize, cells: &[(usize, usize)], take: Vec<usize>| {
            let env = Envelope::of_cells(size, cells.iter().copied());
            let mut b = Band::of_envelope(size, pivots, env, cells.iter().copied(), Vec::new())?;
            b.take = take;
            Some(b)
        };
        Some(Self {
            n,
            m,
            w,
            halves: [
                half(m + w, m, &first, take1)?,
                half(n - m, n - m - w, &second, take2)?,
            ],
        })
    }

    /// Factor both halves (the second on `helper`), then the separator's `S`.
    pub(super) fn factor<T: Entry>(
        &self,
        vals: &[T],
        f: &mut BandFactors<T>,
        helper: Option<&mut Helper>,
    ) -> Result<(), Breakdown> {
        let sf = f.split.get_or_insert_with(Default::default);
        let [f1, f2] = &mut sf.halves;
        let [h1, h2] = &self.halves;
        let (r1, r2) = pair(
            helper,
            || h1.factor_rows(vals, f1),
            || h2.factor_rows(vals, f2),
        );
        r1?;
        r2.map_err(|b| Breakdown {
            row: self.n - 1 - b.row,
        })?;
        let (m, w, n2) = (self.m, self.w, self.n - self.m);
        sf.schur.reset(w);
        for a in 0..w {
            for b in 0..w {
                sf.schur.lu[a * w + b] =
                    h1.trailing(f1, m + a, m + b) + h2.trailing(f2, n2 - 1 - a, n2 - 1 - b);
            }
        }
        sf.schur.factor().map_err(|k| Breakdown { row: m + k })
    }

    /// Solve `A x = b` in place (`x` = `b` on entry, in the pattern's order; `perm` the
    /// band order, `perm[new] = old`): the halves' unknowns gathered in their orders, both
    /// sweeps of both halves (the second on this thread, the first on `helper`), the
    /// separator's dense solve between them.
    pub(super) fn solve_real(
        &self,
        f: &mut BandFactors<f64>,
        x: &mut [f64],
        perm: &[usize],
        mut helper: Option<&mut Helper>,
    ) {
        let Some(sf) = f.split.as_deref_mut() else {
            return;
        };
        let (m, w, n2) = (self.m, self.w, self.n - self.m);
        let SplitFactors {
            halves: [f1, f2],
            head: (x1, _),
            tail: (x2, _),
            schur,
        } = sf;
        let [h1, h2] = &self.halves;
        let (first, second) = perm.split_at(m + w);
        x1.clear();
        x1.extend(first.iter().map(|&old| x[old]));
        x2.clear();
        x2.extend(second.iter().rev().map(|&old| x[old]));
        // the separator's right-hand side is taken once, by the first half
        x2.resize(n2, 0.0);
        // the second half on this thread: with the first half here the helper's sweeps took a
        // third longer than this thread's (perf, P2 with 1000 elements), so the same time
        pair(
            helper.as_deref_mut(),
            || h2.real_sweep(f2, x2, Sweep::Forward),
            || h1.real_sweep(f1, x1, Sweep::Forward),
        );
        for a in 0..w {
            schur.rhs[a] = x1[m + a] + x2[n2 - 1 - a];
        }
        schur.solve();
        for a in 0..w {
            x1[m + a] = schur.rhs[a];
            x2[n2 - 1 - a] = schur.rhs[a];
        }
        pair(
            helper,
            || h2.real_sweep(f2, x2, Sweep::Backward),
            || h1.real_sweep(f1, x1, Sweep::Backward),
        );
        for (&v, &old) in x1.iter().zip(first) {
            x[old] = v;
        }
        for (&v, &old) in x2.iter().zip(second.iter().rev()) {
            x[old] = v;
        }
    }

    /// [`solve_real`](Self::solve_real) of `re + i im`, the parts apart.
    pub(super) fn solve_complex(
        &self,
        f: &mut BandFactors<c64>,
        (re, im): (&mut [f64], &mut [f64]),
        perm: &[usize],
        mut helper: Option<&mut Helper>,
    ) {
        let Some(sf) = f.split.as_deref_mut() else {
            return;
        };
        let (m, w, n2) = (self.m, self.w, self.n - self.m);
        let SplitFactors {
            halves: [f1, f2],
            head: (xr, xi),
            tail: (yr, yi),
            schur,
        } = sf;
        let [h1, h2] = &self.halves;
        let (first, second) = perm.split_at(m + w);
        for (part, (x, y)) in [(&*re, (&mut *xr, &mut *yr)), (&*im, (&mut *xi, &mut *yi))] {
            x.clear();
            x.extend(first.iter().map(|&old| part[old]));
            y.clear();
            y.extend(second.iter().rev().map(|&old| part[old]));
            y.resize(n2, 0.0);
        }
        // the second half here (see `solve_real`)
        pair(
            helper.as_deref_mut(),
            || h2.complex_sweep(f2, yr, yi, Sweep::Forward),
            || h1.complex_sweep(f1, xr, xi, Sweep::Forward),
        );
        for a in 0..w {
            let k = n2 - 1 - a;
            schur.rhs[a] = c64::new(xr[m + a] + yr[k], xi[m + a] + yi[k]);
        }
        schur.solve();
        for a in 0..w {
            let k = n2 - 1 - a;
            let v = schur.rhs[a];
            (xr[m + a], xi[m + a]) = (v.re, v.im);
            (yr[k], yi[k]) = (v.re, v.im);
        }
        pair(
            helper,
            || h2.complex_sweep(f2, yr, yi, Sweep::Backward),
            || h1.complex_sweep(f1, xr, xi, Sweep::Backward),
        );
        for (part, (x, y)) in [(re, (&*xr, &*yr)), (im, (&*xi, &*yi))] {
            for (&v, &old) in x.iter().zip(first) {
                part[old] = v;
            }
            for (&v, &old) in y.iter().zip(second.iter().rev()) {
                part[old] = v;
            }
        }
    }
}

impl Band {
    /// Entry `(i, j)` of the band storage of `f` (zero outside the band): past the pivots,
    /// the half's part of its separator's Schur complement.
    fn trailing<T: Entry>(&self, f: &BandFactors<T>, i: usize, j: usize) -> T {
        if j + self.p >= i && j <= i + self.q {
            f.vals[i * self.width() + j + self.p - i]
        } else {
            T::real(0.0)
        }
    }
}

/// A small dense LU with partial pivoting (Golub & Van Loan, Alg. 3.4.1), row-major.
#[derive(Debug, Default)]
struct Dense<T> {
    w: usize,
    lu: Vec<T>,
    /// Row `k` of the factors is row `piv[k]` of the matrix.
    piv: Vec<usize>,
    /// The right-hand side, and the solution, of [`Dense::solve`].
    rhs: Vec<T>,
    tmp: Vec<T>,
}

impl<T: Entry> Dense<T> {
    /// A zero `w × w` matrix in `lu`.
    fn reset(&mut self, w: usize) {
        self.w = w;
        self.lu.clear();
        self.lu.resize(w * w, T::real(0.0));
        self.piv.clear();
        self.piv.extend(0..w);
        self.rhs.resize(w, T::real(0.0));
        self.tmp.resize(w, T::real(0.0));
    }

    /// Factor `lu` in place; `Err(k)` if column `k` has no pivot above [`PIVOT_FLOOR`] times
    /// the largest entry.
    fn factor(&mut self) -> Result<(), usize> {
        let (w, a) = (self.w, &mut self.lu);
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs1()));
        for k in 0..w {
            let mut r = k;
            for i in k + 1..w {
                if a[i * w + k].abs1() > a[r * w + k].abs1() {
                    r = i;
                }
            }
            let size = a[r * w + k].abs1();
            if !size.is_finite() || size <= PIVOT_FLOOR * scale {
                return Err(k);
            }
            if r != k {
                for j in 0..w {
                    a.swap(k * w + j, r * w + j);
                }
                self.piv.swap(k, r);
            }
            let inv = T::real(1.0) / a[k * w + k];
            for i in k + 1..w {
                let l = a[i * w + k] * inv;
                a[i * w + k] = l;
                for j in k + 1..w {
                    a[i * w + j] = a[i * w + j] - l * a[k * w + j];
                }
            }
        }
        Ok(())
    }

    /// Solve with the factors, `rhs` in place.
    fn solve(&mut self) {
        let (w, a) = (self.w, &self.lu);
        for (t, &p) in self.tmp.iter_mut().zip(&self.piv) {
            *t = self.rhs[p];
        }
        let y = &mut self.tmp;
        for i in 0..w {
            for j in 0..i {
                y[i] = y[i] - a[i * w + j] * y[j];
            }
        }
        for i in (0..w).rev() {
            for j in i + 1..w {
                y[i] = y[i] - a[i * w + j] * y[j];
            }
            y[i] = y[i] / a[i * w + i];
        }
        self.rhs.copy_from_slice(y);
    }
}
