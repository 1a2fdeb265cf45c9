//! The generated model functions: signature, bindings, temporaries, result.

use super::*;

/// Builds the symbolic functions of one module.
pub(super) struct Functions<'a> {
    pub(super) names: &'a Names,
}

/// How a function returns its outputs.
pub(super) enum Sink {
    /// `let mut out = init;`, then `out{place} = value;` for the non-zero outputs, then
    /// `out` (or just `init` when all are zero).
    Fill { init: String, places: Vec<String> },
    /// The outputs themselves: one is the result, several a tuple.
    Tail,
}

impl Functions<'_> {
    /// `M(q, t)`.
    pub(super) fn mass_matrix(&self, m: &ExprMatrix) -> Function {
        let (places, exprs) = matrix_places("", m);
        let init = "SMatrix::<f64, NQ, NQ>::zeros()".to_string();
        self.function("pub fn mass_matrix", &[T, Q, P], "SMatrix<f64, NQ, NQ>", Sink::Fill { init, places }, exprs)
    }

    /// `(M, Q − h)` for `rhs` in one body, so that M and h share their
    /// subexpressions, with sines and cosines of angle sums expanded
    /// ([`super::trig`]).
    pub(super) fn rhs_terms(&self, doc: &Doc) -> Function {
        let (mut places, mut exprs) = matrix_places(".0", &doc.mass_matrix);
        for (i, (q, h)) in doc.generalized_forces.iter().zip(&doc.h).enumerate() {
            places.push(format!(".1[{i}]"));
            exprs.push(match (q.is_zero(), h.is_zero()) {
                (_, true) => q.clone(),
                (true, false) => h.negated(),
                (false, false) => {
                    let mut ts = match q {
                        Expr::Add(ts) => ts.clone(),
                        q => vec![q.clone()],
                    };
                    match h.negated() {
                        Expr::Add(hs) => ts.extend(hs),
                        h => ts.push(h),
                    }
                    Expr::Add(ts)
                }
            });
        }
        let exprs = exprs.iter().map(expand_angle_sums).collect();
        let init = "(SMatrix::<f64, NQ, NQ>::zeros(), SVector::<f64, NQ>::zeros())".to_string();
        let ret = "(SMatrix<f64, NQ, NQ>, SVector<f64, NQ>)";
        self.function("fn rhs_terms", &[T, Q, Qd, U, P], ret, Sink::Fill { init, places }, exprs)
    }

    /// A function returning `SVector<f64, NQ>`.
    pub(super) fn vector(&self, name: &str, args: &[Arg], v: &[Expr]) -> Function {
        self.vector_of("NQ", name, args, v)
    }

    /// A function returning `SVector<f64, {len}>`.
    pub(super) fn vector_of(&self, len: &str, name: &str, args: &[Arg], v: &[Expr]) -> Function {
        let places = (0..v.len()).map(|i| format!("[{i}]")).collect();
        let init = format!("SVector::<f64, {len}>::zeros()");
        let ret = format!("SVector<f64, {len}>");
        self.function(&format!("pub fn {name}"), args, &ret, Sink::Fill { init, places }, v.to_vec())
    }

    /// A function returning one `f64`.
    pub(super) fn scalar(&self, name: &str, args: &[Arg], e: &Expr) -> Function {
        self.function(&format!("pub fn {name}"), args, "f64", Sink::Tail, vec![e.clone()])
    }

    /// `(T, V)`.
    pub(super) fn energy(&self, t: &Expr, v: &Expr) -> Function {
        self.function("pub fn energy", &[T, Q, Qd, P], "(f64, f64)", Sink::Tail, vec![t.clone(), v.clone()])
    }

    /// The bodies' positions r_S.
    pub(super) fn positions(&self, doc: &Doc) -> Function {
        let mut places = Vec::new();
        let mut exprs = Vec::new();
        for (b, body) in doc.bodies.iter().enumerate() {
            for (i, e) in body.position.iter().enumerate() {
                places.push(format!("[{b}][{i}]"));
                exprs.push(e.clone());
            }
        }
        let init = "[SVector::<f64, 3>::zeros(); NBODIES]".to_string();
        self.function("pub fn positions", &[T, Q, P], "[SVector<f64, 3>; NBODIES]", Sink::Fill { init, places }, exprs)
    }

    /// The bodies' Jacobians J_rq.
    pub(super) fn jacobians(&self, doc: &Doc) -> Function {
        let mut places = Vec::new();
        let mut exprs = Vec::new();
        for (b, body) in doc.bodies.iter().enumerate() {
            let (p, e) = matrix_places(&format!("[{b}]"), &body.jacobian);
            places.extend(p);
            exprs.extend(e);
        }
        let init = "[SMatrix::<f64, 3, NQ>::zeros(); NBODIES]".to_string();
        let ret = "[SMatrix<f64, 3, NQ>; NBODIES]";
        self.function("pub fn jacobians", &[T, Q, P], ret, Sink::Fill { init, places }, exprs)
    }

    /// `frame_pose_<name>`, `frame_jacobian_<name>` and `frame_bias_<name>` of a frame
    /// of interest.
    pub(super) fn frame_of_interest(&self, fr: &crate::emit::ir::FrameOfInterestDoc) -> FrameCtx {
        let id = rust_ident(&fr.name).to_lowercase();
        let (mut places, mut exprs): (Vec<String>, Vec<Expr>) =
            fr.position.iter().enumerate().map(|(i, e)| (format!(".0[{i}]"), e.clone())).unzip();
        let (p, e) = matrix_places(".1", &fr.rotation);
        places.extend(p);
        exprs.extend(e);
        let init = "(SVector::<f64, 3>::zeros(), SMatrix::<f64, 3, 3>::zeros())".to_string();
        let pose = self.function(
            &format!("pub fn frame_pose_{id}"),
            &[T, Q, P],
            "(SVector<f64, 3>, SMatrix<f64, 3, 3>)",
            Sink::Fill { init, places },
            exprs,
        );
        let (mut places, mut exprs) = matrix_places(".0", &fr.jacobian);
        let (p, e) = matrix_places(".1", &fr.jacobian_body);
        places.extend(p);
        exprs.extend(e);
        let init = "(FrameJacobian::zeros(), FrameJacobian::zeros())".to_string();
        let jacobian = self.function(
            &format!("pub fn frame_jacobian_{id}"),
            &[T, Q, P],
            "(FrameJacobian, FrameJacobian)",
            Sink::Fill { init, places },
            exprs,
        );
        let (mut places, mut exprs): (Vec<String>, Vec<Expr>) =
            fr.bias.iter().enumerate().map(|(i, e)| (format!(".0[{i}]"), e.clone())).unzip();
        places.extend((0..6).map(|i| format!(".1[{i}]")));
        exprs.extend(fr.bias_body.iter().cloned());
        let init = "(SVector::<f64, 6>::zeros(), SVector::<f64, 6>::zeros())".to_string();
        let bias = self.function(
            &format!("pub fn frame_bias_{id}"),
            &[T, Q, Qd, P],
            "(SVector<f64, 6>, SVector<f64, 6>)",
            Sink::Fill { init, places },
            exprs,
        );
        FrameCtx { name: fr.name.clone(), pose, jacobian, bias }
    }

    /// `M, C, G, K, N, F` of the linear model (and W, T_s, E of a constrained one; A and
    /// B zero).
    pub(super) fn coefficients(&self, l: &crate::emit::ir::LinearDoc) -> Function {
        let mut places = Vec::new();
        let mut exprs = Vec::new();
        let mut fields = vec![("m", &l.m), ("c", &l.c), ("g", &l.g), ("k", &l.k), ("n", &l.n), ("f", &l.f)];
        if let Some(c) = &l.constrained {
            fields.extend([("w", &c.tangent), ("ts", &c.velocity_map), ("e", &c.position_rates)]);
        }
        for (field, m) in fields {
            let (p, e) = matrix_places(&format!(".{field}"), m);
            places.extend(p);
            exprs.extend(e);
        }
        let init = "Linear::zeros()".to_string();
        let args: &[Arg] = if l.time_variant { &[T, P] } else { &[P] };
        self.function("fn linear_coefficients", args, "Linear", Sink::Fill { init, places }, exprs)
    }

    /// A function (`head` is `pub fn name`) of `args` returning `ret`, computing
    /// `exprs` into `sink`.
    pub(super) fn function(&self, head: &str, args: &[Arg], ret: &str, sink: Sink, exprs: Vec<Expr>) -> Function {
        let body = Body::new(self.names, sink, exprs);
        let params: Vec<String> = args
            .iter()
            .map(|a| {
                let (n, ty) = a.decl();
                let unused = if body.args.contains(a) { "" } else { "_" };
                format!("{unused}{n}: {ty}")
            })
            .collect();
        Function { signature: signature(head, &params, ret), body: body.lines.join("\n") }
    }
}

/// The places `{prefix}[(i, j)]` and entries of a matrix, rows first.
pub(super) fn matrix_places(prefix: &str, m: &ExprMatrix) -> (Vec<String>, Vec<Expr>) {
    let mut places = Vec::new();
    let mut exprs = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            places.push(format!("{prefix}[({i}, {j})]"));
            exprs.push(e.clone());
        }
    }
    (places, exprs)
}

/// A function body: its lines (indented) and the arguments it reads.
pub(super) struct Body {
    pub(super) lines: Vec<String>,
    pub(super) args: Vec<Arg>,
}

impl Body {
    /// Bindings of the symbols used, temporaries, then the result.
    pub(super) fn new(names: &Names, sink: Sink, exprs: Vec<Expr>) -> Body {
        // Zero outputs of a filled result stay as initialised.
        let (fill, exprs) = match sink {
            Sink::Fill { init, places } => {
                let (p, e): (Vec<String>, Vec<Expr>) =
                    places.into_iter().zip(exprs).filter(|(_, e)| !e.is_zero()).unzip();
                (Some((init, p)), e)
            }
            Sink::Tail => (None, exprs),
        };
        let mut used = BTreeSet::new();
        let local: Vec<Expr> = exprs.iter().map(|e| names.localise(e, &mut used)).collect();
        let needed = names.closure(&mut used);
        let (lower, outputs) = Lowering::run(&names.temp, &local, fill.as_ref().map(|(_, p)| p.as_slice()));
        let mut lines = bindings(names, &used);
        for k in needed {
            lines.extend(intermediate_lines(names.ident(Source::Inter(k)), &names.inter[k].0));
        }
        lines.extend(lower.statements(&names.temp, &outputs, fill.as_ref()));
        let lines = lines.into_iter().map(wrapped).collect();
        let mut args: Vec<Arg> = used.iter().filter_map(|s| s.arg()).collect();
        args.dedup();
        Body { lines, args }
    }
}

/// `let x = q[0];` for each symbol used, in the order of [`Source`].
pub(super) fn bindings(names: &Names, used: &BTreeSet<Source>) -> Vec<String> {
    used.iter()
        .filter(|s| !matches!(s, Source::Inter(_)))
        .filter(|s| !(**s == Source::Time && names.ident(**s) == "t"))
        .map(|s| format!("{INDENT}let {} = {};", names.ident(*s), names.value(*s)))
        .collect()
}
