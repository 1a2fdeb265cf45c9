//! The document's sections: energies, equations of motion, constraints, the linear
//! model, kinematics.

use super::*;

impl Printer<'_> {
    /// Matrices as `lhs = [..]` lines of one `align*`, zero matrices together at
    /// the end as `A = B = 0`. A matrix too wide for a line is given entry by entry,
    /// after a line `lhs = [A_ij]`: the entries that are not zero, of a symmetric
    /// matrix those on and above the diagonal.
    pub(super) fn define(&self, defs: &[Def]) -> String {
        let mut eqs: Vec<Eq> = Vec::new();
        let mut zeros: Vec<&str> = Vec::new();
        for d in defs {
            if d.m.iter().flatten().all(Expr::is_zero) {
                zeros.push(&d.lhs);
            } else if is_identity(d.m) {
                eqs.push(Eq::new(&d.lhs, vec!["\\mathbf{I}".into()]));
            } else if let Some(b) = self.bmatrix(&d.lhs, d.m) {
                eqs.push(Eq::new(&d.lhs, vec![b]));
            } else {
                eqs.extend(self.entries(d));
            }
        }
        if let Some((first, rest)) = zeros.split_first() {
            let chain: Vec<String> = rest.iter().map(|z| format!("{z} = ")).collect();
            eqs.push(Eq::new(*first, vec![format!("{}\\mathbf{{0}}", chain.concat())]));
        }
        if eqs.is_empty() {
            String::new()
        } else {
            align(&eqs, false)
        }
    }

    /// `lhs = [A_ij]` and the entries.
    pub(super) fn entries(&self, d: &Def) -> Vec<Eq> {
        let vector = d.m.iter().all(|r| r.len() == 1);
        let big = d.m.len().max(d.m.first().map_or(0, Vec::len)) > 9;
        let index = |i: usize, j: usize| match (vector, big) {
            (true, _) => format!("{}", i + 1),
            (false, false) => format!("{}{}", i + 1, j + 1),
            (false, true) => format!("{},{}", i + 1, j + 1),
        };
        let mut eqs = Vec::new();
        let mut omitted = false;
        for (i, row) in d.m.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                if d.symmetric && j < i {
                    continue;
                }
                if e.is_zero() {
                    omitted = true;
                    continue;
                }
                eqs.push(Eq::new(format!("{}_{{{}}}", d.entry, index(i, j)), self.pieces(e)));
            }
        }
        let e = &d.entry;
        let mut notes: Vec<&str> = Vec::new();
        if d.symmetric {
            notes.push("symmetric");
        }
        if omitted {
            notes.push("zeros not listed");
        }
        let all = if vector { format!("{e}_{{i}}") } else { format!("{e}_{{ij}}") };
        let mut head = vec![format!("\\begin{{bmatrix}} {all} \\end{{bmatrix}}")];
        if !notes.is_empty() {
            head.push(format!("\\quad \\text{{({})}}", notes.join(", ")));
        }
        eqs.insert(0, Eq::new(&d.lhs, head));
        eqs
    }

    /// The "where" block: each named intermediate defined, in order.
    pub(super) fn intermediates(&self, doc: &Doc) -> Option<String> {
        if doc.intermediates.is_empty() {
            return None;
        }
        let eqs: Vec<Eq> = doc.intermediates.iter().map(|(n, e)| Eq::new(self.sym(n), self.pieces(e))).collect();
        Some(align(&eqs, false))
    }

    pub(super) fn energies(&self, doc: &Doc) -> String {
        let eqs = [("E_{\\mathrm{kin}}", &doc.kinetic), ("E_{\\mathrm{pot}}", &doc.potential), ("D", &doc.dissipation)];
        align(&eqs.map(|(lhs, e)| Eq::new(lhs, self.pieces(e))), false)
    }

    pub(super) fn eom(&self, doc: &Doc) -> String {
        let col = |v: &[Expr]| v.iter().map(|e| vec![e.clone()]).collect::<ExprMatrix>();
        let (h, q) = (col(&doc.h), col(&doc.generalized_forces));
        let mass = Def {
            symmetric: is_symmetric(&doc.mass_matrix),
            ..Def::new("\\mathbf{M}(\\mathbf{q})", "M", &doc.mass_matrix)
        };
        let h =
            Def::new(format!("\\mathbf{{h}}(\\mathbf{{q}}, \\dot{{\\mathbf{{q}}}}, {})", self.sym(&doc.time)), "h", &h);
        self.define(&[mass, h, Def::new("\\mathbf{Q}", "Q", &q)])
    }

    /// `Σ_j M_kj q̈_j + h_k = Q_k`, one per coordinate.
    pub(super) fn scalar_equations(&self, doc: &Doc) -> Vec<Eq> {
        let rows = doc.mass_matrix.iter().zip(&doc.h).zip(&doc.generalized_forces);
        rows.map(|((m_row, h), q)| {
            let mut terms: Vec<Expr> =
                m_row.iter().zip(&doc.accelerations).filter(|(m, _)| !m.is_zero()).map(|(m, a)| times(m, a)).collect();
            match h {
                Expr::Add(ts) => terms.extend(ts.iter().cloned()),
                e if !e.is_zero() => terms.push(e.clone()),
                _ => {}
            }
            let lhs = if terms.is_empty() { Expr::int(0) } else { sum(terms) };
            let mut pieces = self.pieces(&lhs);
            let mut rhs = self.pieces(q);
            rhs[0] = format!("= {}", rhs[0]);
            pieces.extend(rhs);
            Eq::new("", pieces)
        })
        .collect()
    }

    /// The constraints Φ = 0 and Ψ = 0, the velocity transform q̇ = T q̇_i + τ and the
    /// reduced equations M_r q̈_i + h_r = Q_r (notes 2.2.8).
    pub(super) fn constraints(&self, doc: &Doc, c: &ConstraintsDoc) -> Constraints {
        let listed = |name: &str, xs: &[Expr]| {
            (!xs.is_empty()).then(|| {
                let eqs: Vec<Eq> = xs
                    .iter()
                    .enumerate()
                    .map(|(i, e)| Eq::new(format!("{name}_{{{}}}", i + 1), self.pieces(e)))
                    .collect();
                align(&eqs, false)
            })
        };
        let col = |v: &[Expr]| v.iter().map(|e| vec![e.clone()]).collect::<ExprMatrix>();
        let names = |idx: &[usize]| idx.iter().map(|&k| doc.velocities[k].clone()).collect::<Vec<_>>();
        let tau = col(&c.tau);
        let transform =
            self.define(&[Def::new("\\mathbf{T}", "T", &c.t), Def::new("\\boldsymbol{\\tau}", "\\tau", &tau)]);
        let (h, q) = (col(&c.h), col(&c.generalized_forces));
        let mass =
            Def { symmetric: is_symmetric(&c.mass_matrix), ..Def::new("\\mathbf{M}_{r}", "M^{r}", &c.mass_matrix) };
        let reduced =
            self.define(&[mass, Def::new("\\mathbf{h}_{r}", "h^{r}", &h), Def::new("\\mathbf{Q}_{r}", "Q^{r}", &q)]);
        Constraints {
            holonomic: listed("\\Phi", &c.holonomic),
            nonholonomic: listed("\\Psi", &c.nonholonomic),
            dependent: self.row_vector(&names(&c.dependent)),
            independent: self.row_vector(&names(&c.independent)),
            transform,
            reduced,
        }
    }

    pub(super) fn linear(&self, doc: &Doc, l: &LinearDoc) -> Linear {
        let t = if l.time_variant { format!("({})", self.sym(&doc.time)) } else { String::new() };
        let has_inputs = !doc.inputs.is_empty();
        let rhs = if has_inputs { "\\mathbf{F}\\,\\Delta\\mathbf{u}" } else { "\\Delta\\mathbf{Q}" };
        // A constrained model: accelerations and velocities q̇_i, positions q_s.
        let cl = l.constrained.as_ref();
        let (vel, pos) = if cl.is_some() { ("_{i}", "_{s}") } else { ("", "") };
        let nonholonomic = cl.filter(|c| c.positions.len() != c.velocities.len());
        let mut equation = format!(
            "\\mathbf{{M}}{t}\\,\\Delta\\ddot{{\\mathbf{{q}}}}{vel} + \\left(\\mathbf{{C}}{t} + \\mathbf{{G}}{t}\\right)\\Delta\\dot{{\\mathbf{{q}}}}{vel} + \\left(\\mathbf{{K}}{t} + \\mathbf{{N}}{t}\\right)\\Delta\\mathbf{{q}}{pos} = {rhs}"
        );
        if nonholonomic.is_some() {
            equation = format!(
                "\\begin{{aligned}}\n    &{equation},\\\\\n    &\\Delta\\dot{{\\mathbf{{q}}}}_{{s}} = \\mathbf{{E}}{t}\\,\\Delta\\mathbf{{q}}_{{s}} + \\mathbf{{T}}_{{s}}{t}\\,\\Delta\\dot{{\\mathbf{{q}}}}_{{i}}\n  \\end{{aligned}}"
            );
        }
        let mut defs: Vec<Def> = [("M", &l.m), ("C", &l.c), ("G", &l.g), ("K", &l.k), ("N", &l.n)]
            .into_iter()
            .map(|(s, m)| Def::new(format!("\\mathbf{{{s}}}{t}"), s, m))
            .collect();
        if has_inputs {
            defs.push(Def::new(format!("\\mathbf{{F}}{t}"), "F", &l.f));
        }
        if let Some(c) = nonholonomic {
            defs.push(Def::new(format!("\\mathbf{{E}}{t}"), "E", &c.position_rates));
            defs.push(Def::new(format!("\\mathbf{{T}}_{{s}}{t}"), "T^{s}", &c.velocity_map));
        }
        let holonomic = cl.filter(|c| c.positions.len() < c.tangent.len());
        if let Some(c) = holonomic {
            defs.push(Def::new(format!("\\mathbf{{W}}{t}"), "W", &c.tangent));
        }
        let independent = cl.map(|c| {
            let mut s = format!(
                "in the independent coordinates $\\mathbf{{q}}_{{s}} = {}$ and velocities $\\dot{{\\mathbf{{q}}}}_{{i}} = {}$ (from the reduced equations",
                self.row_vector(&c.positions),
                self.row_vector(&c.velocities)
            );
            if holonomic.is_some() {
                s.push_str("; the dependent coordinates follow on the holonomic constraints as $\\Delta\\mathbf{q} = \\mathbf{W}\\,\\Delta\\mathbf{q}_{s}$");
            }
            if nonholonomic.is_some() {
                s.push_str("; the second row is the linearized velocity transform");
            }
            s.push(')');
            s
        });
        let state_space = match (&l.a, &l.b) {
            (Some(a), Some(b)) => Some(self.define(&[
                Def::new(format!("\\mathbf{{A}}{t}"), "A", a),
                Def::new(format!("\\mathbf{{B}}{t}"), "B", b),
            ])),
            _ => None,
        };
        let outputs = (!l.outputs.is_empty()).then(|| {
            let names: Vec<String> = l.outputs.iter().map(|n| self.output(n)).collect();
            let y =
                format!("\\mathbf{{y}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}", names.join(" & "));
            let m = self.define(&[
                Def::new("\\mathbf{C}_{\\mathrm{meas}}", "C^{\\mathrm{meas}}", &l.c_meas),
                Def::new("\\mathbf{D}_{\\mathrm{meas}}", "D^{\\mathrm{meas}}", &l.d_meas),
            ]);
            format!("\\begin{{equation*}}\n  {y}\n\\end{{equation*}}\nwith\n{m}")
        });
        let u = if has_inputs { "\\Delta\\mathbf{u}" } else { "\\Delta\\mathbf{Q}" };
        Linear {
            reference: self.row_vector_of(&l.reference),
            reference_inputs: l
                .reference_inputs
                .iter()
                .any(|u| !u.is_zero())
                .then(|| self.row_vector_of(&l.reference_inputs)),
            time_variant: l.time_variant,
            equation,
            matrices: self.define(&defs),
            state: format!(
                "\\mathbf{{z}} = \\begin{{bmatrix}} \\Delta\\mathbf{{q}}{pos} \\\\ \\Delta\\dot{{\\mathbf{{q}}}}{vel} \\end{{bmatrix}}, \\qquad \\mathbf{{u}} = {u}"
            ),
            independent,
            nonholonomic: nonholonomic.is_some(),
            state_space,
            outputs,
            warnings: l.warnings.iter().map(|w| text(w)).collect(),
        }
    }

    pub(super) fn kinematics(&self, doc: &Doc) -> Kinematics {
        let f = doc.velocities.len();
        let mut qq = Vec::new();
        for i in 0..f {
            for j in i..f {
                let (a, b) = (self.sym(&doc.velocities[i]), self.sym(&doc.velocities[j]));
                qq.push(if i == j { format!("{}^{{2}}", brace_if_scripted(&a)) } else { format!("2 {a} {b}") });
            }
        }
        let qd_quadratic = format!(
            "\\dot{{\\mathbf{{q}}}}_{{Q}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}",
            qq.join(" & ")
        );
        let bodies = doc.bodies.iter().map(|b| [text(&b.name), self.body(b)]).collect();
        Kinematics { qd_quadratic, bodies }
    }

    pub(super) fn body(&self, b: &BodyDoc) -> String {
        let col = |v: &[Expr]| v.iter().map(|e| vec![e.clone()]).collect::<ExprMatrix>();
        let (r, rt, v) = (col(&b.position), col(&b.jacobian_t), col(&b.velocity));
        let mut defs = vec![
            Def::new("\\mathbf{r}_{S}", "(\\mathbf{r}_{S})", &r),
            Def::new("\\mathbf{J}_{rq}", "(\\mathbf{J}_{rq})", &b.jacobian),
        ];
        let (omega, omega_k) = (b.angular_velocity.as_deref().map(col), b.angular_velocity_body.as_deref().map(col));
        if !b.jacobian_t.iter().all(Expr::is_zero) {
            defs.push(Def::new(
                "\\frac{\\partial \\mathbf{r}_{S}}{\\partial t}",
                "\\left(\\frac{\\partial \\mathbf{r}_{S}}{\\partial t}\\right)",
                &rt,
            ));
        }
        defs.push(Def::new("\\mathbf{K}_{rq}", "(\\mathbf{K}_{rq})", &b.k_matrix));
        defs.push(Def::new("\\mathbf{v}_{S}", "(\\mathbf{v}_{S})", &v));
        if let Some(a) = &b.rotation {
            defs.push(Def::new("\\mathbf{A}_{IK}", "(\\mathbf{A}_{IK})", a));
        }
        if let Some(w) = &omega {
            defs.push(Def::new("{}_{I}\\boldsymbol{\\omega}", "({}_{I}\\boldsymbol{\\omega})", w));
        }
        if let Some(w) = &omega_k {
            defs.push(Def::new("{}_{K}\\boldsymbol{\\omega}", "({}_{K}\\boldsymbol{\\omega})", w));
        }
        self.define(&defs)
    }

    /// A frame of interest: r_P, A_IK, the Jacobians and the bias accelerations.
    pub(super) fn frame_of_interest(&self, f: &crate::emit::ir::FrameOfInterestDoc) -> String {
        let col = |v: &[Expr]| v.iter().map(|e| vec![e.clone()]).collect::<ExprMatrix>();
        let (r, b, bk) = (col(&f.position), col(&f.bias), col(&f.bias_body));
        self.define(&[
            Def::new("\\mathbf{r}_{P}", "(\\mathbf{r}_{P})", &r),
            Def::new("\\mathbf{A}_{IK}", "(\\mathbf{A}_{IK})", &f.rotation),
            Def::new("{}_{I}\\mathbf{J}", "({}_{I}\\mathbf{J})", &f.jacobian),
            Def::new("{}_{K}\\mathbf{J}", "({}_{K}\\mathbf{J})", &f.jacobian_body),
            Def::new("{}_{I}\\mathbf{b}", "({}_{I}\\mathbf{b})", &b),
            Def::new("{}_{K}\\mathbf{b}", "({}_{K}\\mathbf{b})", &bk),
        ])
    }

    /// The limits as table rows: the coordinate, then lower, upper, velocity, effort
    /// (`--` where absent).
    pub(super) fn limits(&self, doc: &Doc) -> Vec<[String; 5]> {
        doc.limits
            .iter()
            .map(|l| {
                let cell = |k: &str| {
                    l.bounds
                        .iter()
                        .find(|(n, _, _)| n == k)
                        .map_or("--".to_string(), |(_, e, _)| format!("${}$", self.expr(e)))
                };
                [
                    format!("${}$", self.sym(&l.coordinate)),
                    cell("lower"),
                    cell("upper"),
                    cell("velocity"),
                    cell("effort"),
                ]
            })
            .collect()
    }
}
