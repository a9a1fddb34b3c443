//! Emission of the derivation as plain Rust: straight-line code with shared
//! subexpressions, sums in nested (Horner) form, loop-invariant hoisting
//! (parameters → time node → tail node), and the quadrature rules as bit-exact
//! constants. The expression DAG and its factoring are in [`expr`], the
//! `bandwidths` function of tangent-angle tails in [`bandwidths`], the loops of
//! nested tails in [`nested`]; this module assembles the functions and the module.

mod bandwidths;
mod expr;
mod nested;

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::derive::{Coefficient, Derivation, NestedTail};
use crate::gait::Gait;
use crate::quadrature;
use crate::symbols::ARC;

use bandwidths::*;
use expr::*;
use nested::*;

pub use expr::float_lit;

/// Everything the emitted module needs besides the derivation.
pub struct EmitInput<'a> {
    /// The gait.
    pub gait: &'a Gait,
    /// The derivation.
    pub derivation: &'a Derivation,
    /// Periodic rule size.
    pub time_nodes: usize,
    /// Gauss–Legendre rule size (used only if the derivation needs it).
    pub arc_nodes: usize,
    /// Header comment lines.
    pub header: Vec<String>,
}

/// One emitted sum over the time rule (and the tail rule) of a list of
/// coefficients: `coefficients_with` (the averaged balance) or
/// `instantaneous_with` (the instantaneous force and moment, weighted by the rule).
struct SumSpec<'a> {
    coefs: Vec<&'a Coefficient>,
    nested: Option<&'a NestedTail>,
    name: &'static str,
    doc: String,
}

/// The emitted function of `spec`, and whether it integrates over the tail numerically.
fn sum_function(gait: &Gait, der: &Derivation, spec: &SumSpec<'_>) -> (TokenStream, bool) {
    let (mut dag, param_idents, time_roots) = base_dag(gait, der);
    // a nested tail: its angle at the prelude's nodes, its integrals' values in the
    // density loop and at the tip
    let tail = match spec.nested {
        None => {
            dag.input(ARC, "a", Scope::Arc);
            None
        }
        Some(t) => {
            let uses = spec.coefs.iter().any(|c| crate::symbols::mentions(c.density.as_view(), "tail_phidot"));
            Some(nested_dag(&mut dag, t, uses))
        }
    };

    let coefs = &spec.coefs;
    let nout = Literal::usize_unsuffixed(coefs.len());
    let mut pointwise = Vec::new();
    let mut density = Vec::new();
    let mut constant = Vec::new();
    for c in coefs {
        pointwise.push((!c.pointwise.is_zero()).then(|| dag.add_atom(c.pointwise.as_view())));
        density.push((!c.density.is_zero()).then(|| dag.add_atom(c.density.as_view())));
        constant.push((!c.constant.is_zero()).then(|| dag.add_atom(c.constant.as_view())));
    }
    let length = dag.add_atom(der.length.as_view());

    // use counts and binding decisions
    let n = dag.nodes.len();
    let mut uses = vec![0usize; n];
    let roots: Vec<usize> = pointwise
        .iter()
        .chain(density.iter())
        .chain(constant.iter())
        .flatten()
        .copied()
        .chain(std::iter::once(length))
        .chain(tail.iter().flat_map(|t| t.roots()))
        .collect();
    let needed = reachable(&dag, &roots);
    for (i, &need) in needed.iter().enumerate() {
        if need {
            for c in children(&dag.nodes[i]) {
                uses[c] += 1;
            }
        }
    }
    for &r in &roots {
        uses[r] += 1;
    }
    let mut bound = vec![false; n];
    for i in 0..n {
        let node = &dag.nodes[i];
        let trivial = matches!(node, Node::Const(_) | Node::Input(_));
        if trivial || !needed[i] {
            continue;
        }
        let expensive =
            matches!(node, Node::Chord(_) | Node::Chord2(_) | Node::Sinc(_) | Node::Call(..) | Node::Sqrt(_));
        bound[i] = uses[i] > 1 || expensive;
    }
    // bind every node whose parent lives in a deeper scope (loop-invariant hoisting)
    for (i, &need) in needed.iter().enumerate() {
        if !need {
            continue;
        }
        for c in children(&dag.nodes[i]) {
            if dag.scope[c] < dag.scope[i] && !matches!(dag.nodes[c], Node::Const(_) | Node::Input(_)) {
                bound[c] = true;
            }
        }
    }
    for &r in &roots {
        if !matches!(dag.nodes[r], Node::Const(_) | Node::Input(_)) {
            bound[r] = true;
        }
    }
    for &r in &time_roots {
        if needed[r] && !matches!(dag.nodes[r], Node::Const(_) | Node::Input(_)) {
            bound[r] = true;
        }
    }
    let em = Emitter { dag: &dag, bound };

    let param_lets = em.lets(Scope::Params, &needed);
    let time_lets = em.lets(Scope::Time, &needed);
    let arc_lets = em.lets(Scope::Arc, &needed);

    let mut time_acc = TokenStream::new();
    for (k, p) in pointwise.iter().enumerate() {
        if let Some(p) = p {
            let e = em.bare(*p);
            let kk = Literal::usize_unsuffixed(k);
            time_acc.extend(quote!(acc[#kk] += wt * #e;));
        }
    }
    let mut arc_acc = TokenStream::new();
    let mut dens_to_acc = TokenStream::new();
    for (k, d) in density.iter().enumerate() {
        if let Some(d) = d {
            let e = em.expr(*d);
            let kk = Literal::usize_unsuffixed(k);
            arc_acc.extend(quote!(dens[#kk] += w * (#e);));
            dens_to_acc.extend(quote!(acc[#kk] += wl * dens[#kk];));
        }
    }
    let mut const_acc = TokenStream::new();
    for (k, c) in constant.iter().enumerate() {
        if let Some(c) = c {
            let e = em.bare(*c);
            let kk = Literal::usize_unsuffixed(k);
            const_acc.extend(quote!(out[#kk] += #e;));
        }
    }
    let length_expr = em.bare(length);
    let needs_gauss = density.iter().any(|d| d.is_some());
    let (scratch, arc_loop) = match &tail {
        Some(t) => nested_loop(&em, &needed, t, (&time_acc, &arc_acc, &dens_to_acc), &nout),
        None if needs_gauss => (
            quote!(),
            quote! {
                #time_acc
                let mut dens = [0.0f64; #nout];
                for (&xi, &w) in gauss.node.iter().zip(gauss.weight.iter()) {
                    let a = length * xi;
                    #arc_lets
                    #arc_acc
                }
                let wl = wt * length;
                #dens_to_acc
            },
        ),
        None => (quote!(), time_acc.clone()),
    };
    let tabulated = spec.nested.is_some_and(|t| t.tabulated);
    let tail_arg = if tabulated {
        quote!(tail: &crate::quadrature::TabulatedTail<'_>)
    } else if needs_gauss {
        quote!(gauss: &GaussRule<'_>)
    } else {
        quote!(_gauss: &GaussRule<'_>)
    };
    let (derived_lets, time_inputs) = input_lets(&dag, &needed, quote!(time));
    let (name, doc) = (ident(spec.name), &spec.doc);
    let finish = if const_acc.is_empty() {
        quote!(acc)
    } else {
        quote! {
            let mut out = acc;
            #const_acc
            out
        }
    };
    let code = quote! {
        #[doc = #doc]
        #[allow(non_snake_case, unused_variables, clippy::all)]
        pub fn #name(x: &[f64; NPARAMS], time: &PeriodicRule<'_>, #tail_arg) -> [f64; #nout] {
            let [#(#param_idents),*] = *x;
            #derived_lets
            #param_lets
            let length = #length_expr;
            #scratch
            let mut acc = [0.0f64; #nout];
            for j in 0..time.phase.len() {
                let wt = time.weight[j];
                #time_inputs
                #time_lets
                #arc_loop
            }
            #finish
        }
    };
    (code, needs_gauss)
}

/// Emit the Rust module for a gait, formatted by prettyplease.
pub fn emit(input: &EmitInput<'_>) -> String {
    let gait = input.gait;
    let der = input.derivation;
    let name = &gait.name;
    let doc_fn = format!(
        "The 12 balance coefficients `[a0..a5, A0..A5]` of the `{name}` gait (paper normalisation: both equations \
         multiplied by 2/m; monomials 1, w1, w1², v, w1·v, v²), from parameters in declaration order, with \
         the given quadrature rules (a folded time rule only if `TIME_FOLDED`)."
    );
    let averaged = SumSpec {
        coefs: der.force.iter().chain(der.moment.iter()).collect(),
        nested: der.nested.as_ref(),
        name: "coefficients_with",
        doc: doc_fn,
    };
    let (coefficients_with_fn, needs_gauss) = sum_function(gait, der, &averaged);
    let instant = SumSpec {
        coefs: der.instant_force.iter().chain(der.instant_moment.iter()).chain(der.instant_lateral.iter()).collect(),
        nested: der.instant_nested.as_ref(),
        name: "instantaneous_with",
        doc: format!(
            "The instantaneous force along the heading, moment about O′ and lateral force (along x′) of the \
             `{name}` gait, `(2/m)·F`, `(2/m)·τ` and `(2/m)·F_x` (tail only: no drag, no damping), of a body \
             that may slip sideways at u, as the 39 coefficients `[c0..c12, C0..C12, L0..L12]` of \
             1, w1, w1², v, w1·v, v², dv/dt, dw1/dt, u, w1·u, v·u, u², du/dt, summed over the time rule with \
             its weights: a rule of one node of weight 1 at phase s gives the values at s, a periodic rule \
             their average over a beat (never folded). Nothing is dropped as an exact derivative."
        ),
    };
    let ninstant = Literal::usize_unsuffixed(instant.coefs.len());
    let (instantaneous_with_fn, instant_gauss) = sum_function(gait, der, &instant);
    let planar = SumSpec {
        coefs: der.planar.iter().collect(),
        nested: der.planar_nested.as_ref(),
        name: "planar_with",
        doc: format!(
            "The period averages at constant (w1, v, u) of the `{name}` gait's force along the heading, moment \
             about O′ and lateral force (along x′), `(2/m)·<F_z>`, `(2/m)·<τ>`, `(2/m)·<F_x>` (tail only: no \
             drag, no damping, no body), of a body that may slip sideways at u: `[F0..F9, G0..G9, L0..L9]` of \
             1, w1, w1², v, w1·v, v², u, w1·u, v·u, u², then the mean added mass `[Fu, Fv, Fw, Gu, Gv, Gw, Lu, \
             Lv, Lw]` (the coefficients of du/dt, dv/dt, dw1/dt averaged), with the given quadrature rules (a \
             folded time rule only if `TIME_FOLDED`). With u = 0 the first six of each of F and G are the \
             paper's a0..a5 and A0..A5 without drag and damping."
        ),
    };
    let nplanar = Literal::usize_unsuffixed(planar.coefs.len());
    let (planar_with_fn, planar_gauss) = sum_function(gait, der, &planar);
    let needs_gauss = needs_gauss || instant_gauss || planar_gauss;

    let nparams = gait.parameters.len();
    let nparams_lit = Literal::usize_unsuffixed(nparams);

    // rules as constants
    let folded = der.time_symmetric;
    let tr =
        if folded { quadrature::periodic_folded(input.time_nodes) } else { quadrature::periodic(input.time_nodes) };
    let nt = Literal::usize_unsuffixed(input.time_nodes);
    let time_statics = rule_statics(&tr, ["PHASE", "SIN_PHASE", "COS_PHASE", "TIME_WEIGHT"]);
    let (na, gnodes, gweights) = if needs_gauss {
        let g = quadrature::gauss_legendre(input.arc_nodes);
        (
            input.arc_nodes,
            g.node.iter().map(|&x| float_lit(x)).collect::<Vec<_>>(),
            g.weight.iter().map(|&x| float_lit(x)).collect::<Vec<_>>(),
        )
    } else {
        (0, vec![], vec![])
    };
    let na_lit = Literal::usize_unsuffixed(na);

    let doc_default = format!(
        "The 12 balance coefficients of the `{name}` gait with the built-in rules \
         ({} time nodes{}{}).",
        input.time_nodes,
        if folded { format!(", folded onto {} by the quarter-period symmetry", tr.phase.len()) } else { String::new() },
        if needs_gauss { format!(", {} Gauss–Legendre nodes over the tail", input.arc_nodes) } else { String::new() }
    );

    let nested = der.nested.is_some();
    let gauss_for = if nested { ident("nested_gauss_for") } else { ident("gauss_for") };
    let (default_fn, planar_default_fn, bandwidth_fn, bandwidth_field) = match &der.bandwidth {
        Some(bw) => {
            let bandwidth_code = emit_bandwidths(gait, der, bw);
            let doc = format!(
                "The 12 balance coefficients of the `{name}` gait with rules sized for the parameter point: \
                 the time and tail rules are chosen from [`bandwidths`] by the error models of \
                 `quadrature::periodic_size` and `quadrature::gauss_size` (the built-in {} × {} rules are the \
                 sizes of the convergence study).",
                input.time_nodes, input.arc_nodes
            );
            (
                quote! {
                    #[doc = #doc]
                    #[inline]
                    pub fn coefficients(x: &[f64; NPARAMS]) -> [f64; 12] {
                        let [time, tail] = bandwidths(x);
                        let time = crate::quadrature::periodic_for(time, TIME_FOLDED);
                        let gauss = crate::quadrature::#gauss_for(tail);
                        coefficients_with(x, &time.as_rule(), &gauss.as_rule())
                    }
                },
                quote! {
                    /// The planar body's averages ([`planar_with`]) with the rules [`coefficients`] uses at this point.
                    #[inline]
                    pub fn planar(x: &[f64; NPARAMS]) -> [f64; #nplanar] {
                        let [time, tail] = bandwidths(x);
                        let time = crate::quadrature::periodic_for(time, TIME_FOLDED);
                        let gauss = crate::quadrature::#gauss_for(tail);
                        planar_with(x, &time.as_rule(), &gauss.as_rule())
                    }
                },
                quote! {
                    #bandwidth_code

                    fn bandwidths_dyn(x: &[f64]) -> [f64; 2] {
                        let x: &[f64; NPARAMS] = x.try_into().expect("parameter vector of the gait's length");
                        bandwidths(x)
                    }
                },
                quote!(Some(bandwidths_dyn)),
            )
        }
        None => (
            quote! {
                #[doc = #doc_default]
                #[inline]
                pub fn coefficients(x: &[f64; NPARAMS]) -> [f64; 12] {
                    coefficients_with(x, &TIME_RULE, &GAUSS_RULE)
                }
            },
            quote! {
                /// The planar body's averages ([`planar_with`]) with the built-in rules.
                #[inline]
                pub fn planar(x: &[f64; NPARAMS]) -> [f64; #nplanar] {
                    planar_with(x, &TIME_RULE, &GAUSS_RULE)
                }
            },
            quote!(),
            quote!(None),
        ),
    };

    let desc = &gait.description;
    let param_specs: Vec<TokenStream> = gait
        .parameters
        .iter()
        .map(|p| {
            let (n, u, d) = (&p.name, &p.unit, &p.description);
            let (def, lo, hi) = (float_lit(p.default), float_lit(p.min), float_lit(p.max));
            quote!(ParamSpec { name: #n, unit: #u, default: #def, min: #lo, max: #hi, description: #d })
        })
        .collect();
    let preset_specs: Vec<TokenStream> = gait
        .presets
        .iter()
        .map(|p| {
            let (n, d) = (&p.name, &p.description);
            let vals: Vec<_> = p.values.iter().map(|&x| float_lit(x)).collect();
            quote!(PresetSpec { name: #n, description: #d, values: &[#(#vals),*] })
        })
        .collect();
    if der.nested.as_ref().is_some_and(|t| t.tabulated) {
        let file = quote! {
            use crate::gait::{ParamSpec, PresetSpec};
            use crate::quadrature::PeriodicRule;

            /// Number of parameters of this gait.
            pub const NPARAMS: usize = #nparams_lit;
            /// Name of this gait.
            pub const NAME: &str = #name;
            /// Description of this gait.
            pub const DESCRIPTION: &str = #desc;
            /// Parameters of this gait, as declared in its gait file.
            pub const PARAMETERS: &[ParamSpec] = &[#(#param_specs),*];
            /// Presets of this gait.
            pub const PRESETS: &[PresetSpec] = &[#(#preset_specs),*];

            #coefficients_with_fn

            #instantaneous_with_fn

            #planar_with_fn
        };
        return unparse(input, file);
    }
    let file = quote! {
        use crate::gait::{GaitSpec, ParamSpec, PresetSpec};
        use crate::quadrature::{GaussRule, PeriodicRule};

        /// Name, parameters and presets of this gait, as declared in its gait file.
        pub const SPEC: GaitSpec = GaitSpec {
            name: #name,
            description: #desc,
            parameters: &[#(#param_specs),*],
            presets: &[#(#preset_specs),*],
            time_nodes: TIME_NODES,
            time_folded: TIME_FOLDED,
            arc_nodes: ARC_NODES,
            nested: NESTED,
            coefficients: coefficients_dyn,
            coefficients_with: coefficients_with_dyn,
            instantaneous_with: instantaneous_with_dyn,
            planar: planar_dyn,
            planar_with: planar_with_dyn,
            bandwidths: #bandwidth_field,
            shape_check: None,
            outputs: &[],
        };

        fn planar_dyn(x: &[f64]) -> [f64; #nplanar] {
            let x: &[f64; NPARAMS] = x.try_into().expect("parameter vector of the gait's length");
            planar(x)
        }

        fn planar_with_dyn(x: &[f64], time: &PeriodicRule<'_>, gauss: &GaussRule<'_>) -> [f64; #nplanar] {
            let x: &[f64; NPARAMS] = x.try_into().expect("parameter vector of the gait's length");
            planar_with(x, time, gauss)
        }

        fn coefficients_dyn(x: &[f64]) -> [f64; 12] {
            let x: &[f64; NPARAMS] = x.try_into().expect("parameter vector of the gait's length");
            coefficients(x)
        }

        fn coefficients_with_dyn(x: &[f64], time: &PeriodicRule<'_>, gauss: &GaussRule<'_>) -> [f64; 12] {
            let x: &[f64; NPARAMS] = x.try_into().expect("parameter vector of the gait's length");
            coefficients_with(x, time, gauss)
        }

        fn instantaneous_with_dyn(x: &[f64], time: &PeriodicRule<'_>, gauss: &GaussRule<'_>) -> [f64; #ninstant] {
            let x: &[f64; NPARAMS] = x.try_into().expect("parameter vector of the gait's length");
            instantaneous_with(x, time, gauss)
        }

        /// Number of parameters of this gait.
        pub const NPARAMS: usize = #nparams_lit;
        /// Number of nodes of the built-in periodic (time) rule.
        pub const TIME_NODES: usize = #nt;
        /// Whether the integrands are symmetric about the quarter period, so that the
        /// time rules are folded (`quadrature::periodic_folded`): half the nodes, same result.
        pub const TIME_FOLDED: bool = #folded;
        /// Number of nodes of the built-in Gauss–Legendre rule over the tail (0: closed-form integrals).
        pub const ARC_NODES: usize = #na_lit;
        /// Whether the centreline is a nested tail (a tangent angle not affine in `a`,
        /// integrated at the tail nodes on a composite rule sized by `quadrature::nested_size`).
        pub const NESTED: bool = #nested;

        #time_statics
        static GAUSS_NODE: [f64; #na_lit] = [#(#gnodes),*];
        static GAUSS_WEIGHT: [f64; #na_lit] = [#(#gweights),*];

        /// The built-in periodic rule.
        pub const TIME_RULE: PeriodicRule<'static> =
            PeriodicRule { phase: &PHASE, sin: &SIN_PHASE, cos: &COS_PHASE, weight: &TIME_WEIGHT };
        /// The built-in Gauss–Legendre rule on [0, 1].
        pub const GAUSS_RULE: GaussRule<'static> = GaussRule { node: &GAUSS_NODE, weight: &GAUSS_WEIGHT, panels: 1 };

        #default_fn

        #planar_default_fn

        #bandwidth_fn

        #coefficients_with_fn

        #instantaneous_with_fn

        #planar_with_fn
    };
    unparse(input, file)
}

/// The module's text: the header comment, then the code formatted by prettyplease.
fn unparse(input: &EmitInput<'_>, file: TokenStream) -> String {
    let syntax: syn::File = match syn::parse2(file.clone()) {
        Ok(f) => f,
        Err(e) => panic!("internal: generated code does not parse: {e}\n{file}"),
    };
    let mut text = String::new();
    for h in &input.header {
        text.push_str("// ");
        text.push_str(h);
        text.push('\n');
    }
    text.push('\n');
    text.push_str(&prettyplease::unparse(&syntax));
    text
}
