//! Emission of the derivation as plain Rust: straight-line code with shared
//! subexpressions, sums in nested (Horner) form, loop-invariant hoisting
//! (parameters → time node → tail node), and the quadrature rules as bit-exact constants.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use symbolica::atom::{AtomCore, AtomView};
use symbolica::coefficient::CoefficientView;

use crate::derive::{Bandwidth, Coefficient, Derivation, NestedTail};
use crate::gait::Gait;
use crate::quadrature;
use crate::symbols::{ddot_name, dot_name, ARC, CHORD2_FUNCTIONS, CHORD_FUNCTIONS, OMEGA0, PHASE, SINC_FUNCTIONS};

/// Scope of a value: where in the loop nest it can first be computed. `Tip`,
/// `Node` and `Arc` are siblings inside a time node (a value never combines two
/// of them): the tip terms after the tail's integrals, the prelude over the tail
/// nodes of a nested tail (its angle and the integrands of its cumulative
/// integrals), and the density loop over the tail nodes. `Arc0` is what depends on
/// a nested tail's node but not on time, computed once per node before the time
/// loop; with a value of `Time` it makes one of `Node` ([`join_scopes`]). The order is that
/// of hoisting: a child of a lower scope than its parent is bound outside the parent's loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Scope {
    Params,
    Time,
    Tip,
    Arc0,
    Node,
    Arc,
}

/// The scope of a value computed from values of scopes `a` and `b`.
fn join_scopes(a: Scope, b: Scope) -> Scope {
    use Scope::*;
    match (a, b) {
        (x, y) if x == y => x,
        (Params, x) | (x, Params) => x,
        (Time, Arc0) | (Arc0, Time) | (Arc0, Node) | (Node, Arc0) => Node,
        (Time, x) | (x, Time) => x,
        (x, y) => panic!("internal: values of scopes {x:?} and {y:?} combined"),
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Node {
    Const(u64),
    Input(String),
    Add(Vec<usize>),
    Mul(Vec<usize>),
    Powi(usize, i32),
    Sqrt(usize),
    Call(&'static str, usize),
    Chord(usize),
    Chord2(usize),
    Sinc(usize),
    Field(usize, &'static str),
}

#[derive(Default)]
struct Dag {
    nodes: Vec<Node>,
    scope: Vec<Scope>,
    index: HashMap<Node, usize>,
    inputs: HashMap<String, (usize, Scope)>,
}

impl Dag {
    fn intern(&mut self, node: Node, scope: Scope) -> usize {
        if let Some(&i) = self.index.get(&node) {
            return i;
        }
        let i = self.nodes.len();
        self.nodes.push(node.clone());
        self.scope.push(scope);
        self.index.insert(node, i);
        i
    }

    fn input(&mut self, name: &str, rust: &str, scope: Scope) -> usize {
        let id = self.intern(Node::Input(rust.to_string()), scope);
        self.inputs.insert(name.to_string(), (id, scope));
        id
    }

    fn alias(&mut self, name: &str, id: usize) {
        let s = self.scope[id];
        self.inputs.insert(name.to_string(), (id, s));
    }

    fn constant(&mut self, x: f64) -> usize {
        self.intern(Node::Const(x.to_bits()), Scope::Params)
    }

    fn combine(&mut self, node: Node, children: &[usize]) -> usize {
        let scope = children.iter().map(|&c| self.scope[c]).fold(Scope::Params, join_scopes);
        self.intern(node, scope)
    }

    fn add_atom(&mut self, v: AtomView<'_>) -> usize {
        match v {
            AtomView::Num(n) => self.constant(number(n.get_coeff_view())),
            AtomView::Var(x) if x.get_symbol().get_stripped_name() == crate::symbols::EULER => {
                self.constant(std::f64::consts::E)
            }
            AtomView::Var(x) => {
                let name = x.get_symbol().get_stripped_name().to_string();
                let name = name.as_str();
                self.inputs
                    .get(name)
                    .map(|x| x.0)
                    .unwrap_or_else(|| panic!("internal: no input bound for symbol `{name}`"))
            }
            AtomView::Fun(f) => {
                let name = f.get_symbol().get_stripped_name().to_string();
                let arg = self.add_atom(f.get(0));
                if let Some((_, field)) = CHORD_FUNCTIONS.iter().find(|(n, _)| *n == name) {
                    let ch = self.combine(Node::Chord(arg), &[arg]);
                    return self.combine(Node::Field(ch, field), &[ch]);
                }
                if let Some((_, field)) = CHORD2_FUNCTIONS.iter().find(|(n, _)| *n == name) {
                    let ch = self.combine(Node::Chord2(arg), &[arg]);
                    return self.combine(Node::Field(ch, field), &[ch]);
                }
                if let Some((_, field)) = SINC_FUNCTIONS.iter().find(|(n, _)| *n == name) {
                    let sc = self.combine(Node::Sinc(arg), &[arg]);
                    return self.combine(Node::Field(sc, field), &[sc]);
                }
                let fname: &'static str = match name.as_str() {
                    "sin" => "sin",
                    "cos" => "cos",
                    "exp" => "exp",
                    "log" => "ln",
                    "sqrt" => return self.combine(Node::Sqrt(arg), &[arg]),
                    other => panic!("internal: unknown function `{other}`"),
                };
                self.combine(Node::Call(fname, arg), &[arg])
            }
            AtomView::Pow(p) if crate::symbols::is_euler(p.get_base_exp().0) => {
                // exp(x), which symbolica writes as 𝑒^x
                let arg = self.add_atom(p.get_base_exp().1);
                self.combine(Node::Call("exp", arg), &[arg])
            }
            AtomView::Pow(p) => {
                let (b, e) = p.get_base_exp();
                let base = self.add_atom(b);
                match e {
                    AtomView::Num(n) => match n.get_coeff_view() {
                        CoefficientView::Natural(k, 1, 0, _) => self.combine(Node::Powi(base, k as i32), &[base]),
                        CoefficientView::Natural(1, 2, 0, _) => self.combine(Node::Sqrt(base), &[base]),
                        CoefficientView::Natural(-1, 2, 0, _) => {
                            let s = self.combine(Node::Sqrt(base), &[base]);
                            self.combine(Node::Powi(s, -1), &[s])
                        }
                        other => panic!("internal: unsupported exponent {other:?}"),
                    },
                    _ => panic!("internal: symbolic exponents are not supported"),
                }
            }
            AtomView::Mul(m) => {
                let mut ch: Vec<usize> = m.iter().map(|a| self.add_atom(a)).collect();
                ch.sort_unstable();
                self.combine(Node::Mul(ch.clone()), &ch)
            }
            AtomView::Add(a) => {
                let ch: Vec<usize> = a.iter().map(|a| self.add_atom(a)).collect();
                self.sum(ch)
            }
        }
    }

    /// The sum of the nodes `terms`, factored: terms of each scope are summed
    /// apart (so that loop-invariant partial sums stay hoisted), and each such
    /// sum of products is put in nested (multivariate Horner) form by pulling
    /// out, again and again, the factor that the most terms share. The
    /// symbolic coefficients arrive fully expanded; this roughly halves the
    /// multiplications of the long tail integrands (same values up to rounding).
    fn sum(&mut self, terms: Vec<usize>) -> usize {
        let lists = terms.into_iter().map(|t| self.factors_of(t)).collect();
        self.sum_of_products(lists)
    }

    /// [`Self::sum`] of products given as multisets of factors.
    fn sum_of_products(&mut self, terms: Vec<Vec<usize>>) -> usize {
        let mut by_scope: std::collections::BTreeMap<Scope, Vec<Vec<usize>>> = Default::default();
        for t in terms {
            let scope = t.iter().map(|&f| self.scope[f]).fold(Scope::Params, join_scopes);
            by_scope.entry(scope).or_default().push(t);
        }
        let mut parts: Vec<usize> = by_scope.into_values().map(|group| self.horner(group)).collect();
        // partial sums of different scopes stay nodes of their own (not spliced)
        if parts.len() == 1 {
            return parts[0];
        }
        parts.sort_unstable();
        self.combine(Node::Add(parts.clone()), &parts)
    }

    /// The factors of a product node as a sorted multiset (small integer powers
    /// as repeated factors); any other node is its own single factor.
    fn factors_of(&self, t: usize) -> Vec<usize> {
        let expand = |i: usize, out: &mut Vec<usize>| match self.nodes[i] {
            Node::Powi(b, k) if (2..=8).contains(&k) => out.extend(std::iter::repeat_n(b, k as usize)),
            _ => out.push(i),
        };
        let mut out = Vec::new();
        match &self.nodes[t] {
            Node::Mul(ch) => ch.iter().for_each(|&c| expand(c, &mut out)),
            _ => expand(t, &mut out),
        }
        out.sort_unstable();
        out
    }

    /// Nested form of a sum of products (each a multiset of factors) of one scope.
    fn horner(&mut self, mut terms: Vec<Vec<usize>>) -> usize {
        // the factor shared by the most terms (ties: the lowest scope, then the first)
        let mut count: std::collections::BTreeMap<usize, usize> = Default::default();
        for t in &terms {
            let mut distinct = t.clone();
            distinct.dedup();
            for f in distinct {
                *count.entry(f).or_default() += 1;
            }
        }
        let best = count
            .iter()
            .filter(|&(_, &n)| n >= 2)
            .max_by(|(&fa, &na), (&fb, &nb)| na.cmp(&nb).then(self.scope[fb].cmp(&self.scope[fa])).then(fb.cmp(&fa)))
            .map(|(&f, _)| f);
        let Some(best) = best else {
            let parts: Vec<usize> = terms.into_iter().map(|t| self.product(t)).collect();
            return self.add_nodes(parts);
        };
        let (mut with, without): (Vec<_>, Vec<_>) = terms.drain(..).partition(|t| t.contains(&best));
        for t in &mut with {
            let at = t.iter().position(|&f| f == best).expect("factor present");
            t.remove(at);
        }
        let inner = self.sum_of_products(with);
        let mut factors = self.factors_of(inner);
        factors.push(best);
        factors.sort_unstable();
        let prod = self.product(factors);
        if without.is_empty() {
            return prod;
        }
        let rest = self.horner(without);
        self.add_nodes(vec![prod, rest])
    }

    /// The product of a multiset of factors (repeats become integer powers).
    fn product(&mut self, factors: Vec<usize>) -> usize {
        let mut ch = Vec::new();
        let mut i = 0;
        while i < factors.len() {
            let f = factors[i];
            let k = factors[i..].iter().take_while(|&&g| g == f).count();
            ch.push(if k == 1 { f } else { self.combine(Node::Powi(f, k as i32), &[f]) });
            i += k;
        }
        match ch.len() {
            0 => self.constant(1.0),
            1 => ch[0],
            _ => {
                ch.sort_unstable();
                self.combine(Node::Mul(ch.clone()), &ch)
            }
        }
    }

    /// The flat sum of nodes (nested sums are spliced in).
    fn add_nodes(&mut self, parts: Vec<usize>) -> usize {
        let mut ch = Vec::new();
        for p in parts {
            match &self.nodes[p] {
                Node::Add(inner) => ch.extend(inner.iter().copied()),
                _ => ch.push(p),
            }
        }
        if ch.len() == 1 {
            return ch[0];
        }
        ch.sort_unstable();
        self.combine(Node::Add(ch.clone()), &ch)
    }
}

fn number(c: CoefficientView<'_>) -> f64 {
    match c {
        CoefficientView::Natural(n, d, 0, _) => n as f64 / d as f64,
        other => panic!("internal: unsupported number {other:?}"),
    }
}

/// A floating-point literal that round-trips bit-exactly.
pub fn float_lit(x: f64) -> TokenStream {
    assert!(x.is_finite());
    let lit = Literal::f64_unsuffixed(x.abs());
    debug_assert_eq!(format!("{}", x.abs()).parse::<f64>().unwrap().to_bits(), x.abs().to_bits());
    if x.is_sign_negative() {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

/// `(p0 op p1 op ...)`.
fn join(parts: Vec<TokenStream>, op: TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, p) in parts.into_iter().enumerate() {
        if i > 0 {
            out.extend(op.clone());
        }
        out.extend(p);
    }
    out
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

struct Emitter<'d> {
    dag: &'d Dag,
    bound: Vec<bool>,
}

impl<'d> Emitter<'d> {
    fn name(i: usize) -> Ident {
        ident(&format!("t{i}"))
    }

    /// Expression for node `i` at `scope` (inline unless bound).
    fn expr(&self, i: usize) -> TokenStream {
        if self.bound[i] {
            let n = Self::name(i);
            return quote!(#n);
        }
        match self.dag.nodes[i] {
            Node::Input(_) => self.body(i),
            Node::Const(b) if f64::from_bits(b) >= 0.0 => self.body(i),
            _ => {
                let b = self.body(i);
                quote!((#b))
            }
        }
    }

    /// Expression for node `i` where no parentheses are needed (a `let` or `+=`).
    fn bare(&self, i: usize) -> TokenStream {
        if self.bound[i] {
            let n = Self::name(i);
            return quote!(#n);
        }
        self.body(i)
    }

    fn body(&self, i: usize) -> TokenStream {
        match &self.dag.nodes[i] {
            Node::Const(bits) => float_lit(f64::from_bits(*bits)),
            Node::Input(name) => {
                let n = ident(name);
                quote!(#n)
            }
            Node::Add(ch) => {
                let parts: Vec<TokenStream> = ch.iter().map(|&c| self.expr(c)).collect();
                join(parts, quote!(+))
            }
            Node::Mul(ch) => {
                // fold a leading -1 into a negation
                let mut neg = false;
                let mut parts = Vec::new();
                for &c in ch {
                    if let Node::Const(b) = self.dag.nodes[c] {
                        if f64::from_bits(b) == -1.0 {
                            neg = !neg;
                            continue;
                        }
                    }
                    parts.push(self.expr(c));
                }
                let prod = if parts.is_empty() { quote!(1.0) } else { join(parts, quote!(*)) };
                if neg {
                    quote!(-(#prod))
                } else {
                    prod
                }
            }
            Node::Powi(b, k) => {
                let base = self.expr(*b);
                match *k {
                    0 => quote!(1.0),
                    1 => base,
                    2 => quote!(#base * #base),
                    -1 => quote!(1.0 / #base),
                    k if k > 0 => {
                        let kk = Literal::i32_unsuffixed(k);
                        quote!(#base.powi(#kk))
                    }
                    k => {
                        let kk = Literal::i32_unsuffixed(-k);
                        quote!(1.0 / #base.powi(#kk))
                    }
                }
            }
            Node::Sqrt(b) => {
                let base = self.expr(*b);
                quote!(#base.sqrt())
            }
            Node::Call(f, a) => {
                let arg = self.expr(*a);
                let f = ident(f);
                quote!(#arg.#f())
            }
            Node::Chord(a) => {
                let arg = self.bare(*a);
                quote!(crate::special::chord(#arg))
            }
            Node::Chord2(a) => {
                let arg = self.bare(*a);
                quote!(crate::special::chord2(#arg))
            }
            Node::Sinc(a) => {
                let arg = self.bare(*a);
                quote!(crate::special::sinc(#arg))
            }
            Node::Field(ch, field) => {
                let c = self.expr(*ch);
                let f = ident(field);
                quote!(#c.#f)
            }
        }
    }

    /// `let` statements for all bound nodes of `scope` among `needed`, in order.
    fn lets(&self, scope: Scope, needed: &[bool]) -> TokenStream {
        let mut out = TokenStream::new();
        for (i, &need) in needed.iter().enumerate() {
            if need && self.bound[i] && self.dag.scope[i] == scope {
                let n = Self::name(i);
                let b = self.body(i);
                out.extend(quote!(let #n = #b;));
            }
        }
        out
    }
}

/// A DAG with the inputs every emitted function shares: parameters, `omega0`,
/// `m`, the phase with its tabulated sine and cosine, and the time functions
/// with their rates. Returns the DAG, the parameter identifiers and the time-function nodes.
fn base_dag(gait: &Gait, der: &Derivation) -> (Dag, Vec<Ident>, Vec<usize>) {
    let mut dag = Dag::default();

    // inputs: parameters
    let mut param_idents = Vec::new();
    for p in &gait.parameters {
        let rust = format!("p_{}", p.name);
        dag.input(&p.name, &rust, Scope::Params);
        param_idents.push(ident(&rust));
    }
    dag.input(OMEGA0, "omega0", Scope::Params);
    dag.input("m", "m", Scope::Params);
    // time inputs
    dag.input(PHASE, "s", Scope::Time);
    // time functions as DAG nodes of their own expressions (sin(s), cos(s) from the table)
    let s_node = dag.inputs[PHASE].0;
    let sin_node = dag.combine(Node::Call("sin", s_node), &[s_node]);
    let cos_node = dag.combine(Node::Call("cos", s_node), &[s_node]);
    // make the generic sin(s)/cos(s) nodes resolve to the table entries
    dag.nodes[sin_node] = Node::Input("sin_s".into());
    dag.nodes[cos_node] = Node::Input("cos_s".into());
    // the phase's own rate, where the centreline uses the phase
    let omega0 = dag.inputs[OMEGA0].0;
    dag.alias(&dot_name(PHASE), omega0);
    let mut time_roots = Vec::new();
    for tf in &der.time {
        let v = dag.add_atom(tf.value.as_view());
        let r = dag.add_atom(tf.rate.as_view());
        let acc = dag.add_atom(tf.accel.as_view());
        dag.alias(&tf.name, v);
        dag.alias(&dot_name(&tf.name), r);
        dag.alias(&ddot_name(&tf.name), acc);
        time_roots.push(v);
        time_roots.push(r);
        time_roots.push(acc);
    }
    (dag, param_idents, time_roots)
}

/// Every needed node of the DAG reachable from `roots`.
fn reachable(dag: &Dag, roots: &[usize]) -> Vec<bool> {
    let mut needed = vec![false; dag.nodes.len()];
    let mut stack = roots.to_vec();
    while let Some(i) = stack.pop() {
        if needed[i] {
            continue;
        }
        needed[i] = true;
        stack.extend(children(&dag.nodes[i]));
    }
    needed
}

fn children(node: &Node) -> Vec<usize> {
    match node {
        Node::Const(_) | Node::Input(_) => vec![],
        Node::Add(c) | Node::Mul(c) => c.clone(),
        Node::Powi(b, _)
        | Node::Sqrt(b)
        | Node::Call(_, b)
        | Node::Chord(b)
        | Node::Chord2(b)
        | Node::Sinc(b)
        | Node::Field(b, _) => {
            vec![*b]
        }
    }
}

/// The `let`s of the inputs a function body uses: `omega0` and `m` from the
/// parameters, and the phase, its sine and cosine at node `j` of the periodic rule `rule`.
fn input_lets(dag: &Dag, needed: &[bool], rule: TokenStream) -> (TokenStream, TokenStream) {
    let uses = |name: &str| needed.iter().zip(&dag.nodes).any(|(&nd, node)| nd && *node == Node::Input(name.into()));
    let mut derived = TokenStream::new();
    if uses("omega0") {
        derived.extend(quote!(let omega0 = core::f64::consts::TAU * p_f;));
    }
    if uses("m") {
        derived.extend(quote!(let m = core::f64::consts::PI * p_rho * p_b * p_b / 4.0;));
    }
    let mut time = TokenStream::new();
    if uses("s") {
        time.extend(quote!(let s = #rule.phase[j];));
    }
    if uses("sin_s") {
        time.extend(quote!(let sin_s = #rule.sin[j];));
    }
    if uses("cos_s") {
        time.extend(quote!(let cos_s = #rule.cos[j];));
    }
    (derived, time)
}

/// The `bandwidths` function of a tangent-angle tail. Affine tangents: the largest
/// `|φ1·L|` and `|∂φ/∂s|` (base and tip) over the sample phases. Nested tails: over
/// the sample phases and [`ARC_SAMPLES`] points of the tail, the largest `|∂φ/∂s|`
/// (time), and the largest `|∂φ/∂a|·L` plus, over the rate sources `r`, the largest
/// `L·max|∂³φ/∂r∂a²| / max|∂²φ/∂r∂a|` (how fast the velocity integrands oscillate
/// along the tail: for a travelling wave, its wave number) (tail).
fn emit_bandwidths(gait: &Gait, der: &Derivation, bw: &Bandwidth) -> TokenStream {
    let (mut dag, param_idents, _) = base_dag(gait, der);
    let statics = rule_statics(
        &quadrature::periodic(BANDWIDTH_SAMPLES),
        ["SAMPLE_PHASE", "SAMPLE_SIN", "SAMPLE_COS", "SAMPLE_WEIGHT"],
    );
    let sample_rule = quote! {
        #statics
        /// The phases at which the bandwidths are sampled.
        const SAMPLE_RULE: PeriodicRule<'static> =
            PeriodicRule { phase: &SAMPLE_PHASE, sin: &SAMPLE_SIN, cos: &SAMPLE_COS, weight: &SAMPLE_WEIGHT };
    };
    let doc = "Bandwidths `[time, tail]` of the integrands at a parameter point (rad), which size the \
               quadrature rules (see the generator's `emit_bandwidths`).";
    match bw {
        Bandwidth::Affine { arc, time_base, time_tip } => {
            let roots =
                [dag.add_atom(time_base.as_view()), dag.add_atom(time_tip.as_view()), dag.add_atom(arc.as_view())];
            let needed = reachable(&dag, &roots);
            // every non-trivial node gets a name: the function is small and runs once per call
            let bound: Vec<bool> = dag
                .nodes
                .iter()
                .zip(&needed)
                .map(|(n, &need)| need && !matches!(n, Node::Const(_) | Node::Input(_)))
                .collect();
            let em = Emitter { dag: &dag, bound };
            let param_lets = em.lets(Scope::Params, &needed);
            let time_lets = em.lets(Scope::Time, &needed);
            let [rb, rt, ra] = roots.map(|r| em.bare(r));
            let (derived_lets, inputs) = input_lets(&dag, &needed, quote!(SAMPLE_RULE));
            quote! {
                #sample_rule
                #[doc = #doc]
                #[allow(non_snake_case, unused_variables, clippy::all)]
                pub fn bandwidths(x: &[f64; NPARAMS]) -> [f64; 2] {
                    let [#(#param_idents),*] = *x;
                    #derived_lets
                    #param_lets
                    let mut bw = [0.0f64; 2];
                    for j in 0..SAMPLE_RULE.phase.len() {
                        #inputs
                        #time_lets
                        bw[0] = bw[0].max(f64::abs(#rb)).max(f64::abs(#rt));
                        bw[1] = bw[1].max(f64::abs(#ra));
                    }
                    bw
                }
            }
        }
        Bandwidth::Nested { time, arc, sources } => {
            dag.input(ARC, "a", Scope::Arc0);
            let length = dag.add_atom(der.length.as_view());
            let t = dag.add_atom(time.as_view());
            let ar = dag.add_atom(arc.as_view());
            let src: Vec<(usize, usize)> =
                sources.iter().map(|(g, dg)| (dag.add_atom(g.as_view()), dag.add_atom(dg.as_view()))).collect();
            let mut roots = vec![length, t, ar];
            roots.extend(src.iter().flat_map(|&(g, dg)| [g, dg]));
            let needed = reachable(&dag, &roots);
            let bound: Vec<bool> = dag
                .nodes
                .iter()
                .zip(&needed)
                .map(|(n, &need)| need && !matches!(n, Node::Const(_) | Node::Input(_)))
                .collect();
            let em = Emitter { dag: &dag, bound };
            let param_lets = em.lets(Scope::Params, &needed);
            let arc0_lets = em.lets(Scope::Arc0, &needed);
            let time_lets = em.lets(Scope::Time, &needed);
            let node_lets = em.lets(Scope::Node, &needed);
            let (le, te, ae) = (em.bare(length), em.bare(t), em.bare(ar));
            let (derived_lets, inputs) = input_lets(&dag, &needed, quote!(SAMPLE_RULE));
            let ns = Literal::usize_unsuffixed(src.len().max(1));
            let mut per_source = TokenStream::new();
            for (k, &(g, dg)) in src.iter().enumerate() {
                let (ge, dge) = (em.bare(g), em.bare(dg));
                let kk = Literal::usize_unsuffixed(k);
                per_source.extend(quote! {
                    gmax[#kk] = gmax[#kk].max(f64::abs(#ge));
                    dgmax[#kk] = dgmax[#kk].max(f64::abs(#dge));
                });
            }
            let arc_samples = (0..ARC_SAMPLES).map(|i| {
                // Chebyshev–Lobatto points of [0, 1], both ends included
                float_lit(0.5 * (1.0 - (std::f64::consts::PI * i as f64 / (ARC_SAMPLES - 1) as f64).cos()))
            });
            let na = Literal::usize_unsuffixed(ARC_SAMPLES);
            let statics = rule_statics(
                &quadrature::periodic(NESTED_BANDWIDTH_SAMPLES),
                ["SAMPLE_PHASE", "SAMPLE_SIN", "SAMPLE_COS", "SAMPLE_WEIGHT"],
            );
            quote! {
                #statics
                /// The phases at which the bandwidths are sampled.
                const SAMPLE_RULE: PeriodicRule<'static> =
                    PeriodicRule { phase: &SAMPLE_PHASE, sin: &SAMPLE_SIN, cos: &SAMPLE_COS, weight: &SAMPLE_WEIGHT };
                /// The points of the tail (fractions of its length) at which the bandwidths are sampled.
                static ARC_SAMPLES: [f64; #na] = [#(#arc_samples),*];

                #[doc = #doc]
                #[allow(non_snake_case, unused_variables, unused_mut, clippy::all)]
                pub fn bandwidths(x: &[f64; NPARAMS]) -> [f64; 2] {
                    let [#(#param_idents),*] = *x;
                    #derived_lets
                    #param_lets
                    let length = #le;
                    let (mut time, mut arc) = (0.0f64, 0.0f64);
                    let (mut gmax, mut dgmax) = ([0.0f64; #ns], [0.0f64; #ns]);
                    // the tail's points outside: what depends on the point alone once per point
                    for &xi in ARC_SAMPLES.iter() {
                        let a = length * xi;
                        #arc0_lets
                        for j in 0..SAMPLE_RULE.phase.len() {
                            #inputs
                            #time_lets
                            #node_lets
                            time = time.max(f64::abs(#te));
                            arc = arc.max(f64::abs(#ae) * length);
                            #per_source
                        }
                    }
                    let mut wave = 0.0f64;
                    for k in 0..gmax.len() {
                        if gmax[k] > 0.0 {
                            wave = wave.max(dgmax[k] * length / gmax[k]);
                        }
                    }
                    [time, arc + wave]
                }
            }
        }
    }
}

/// Phases at which a nested tail's bandwidths are sampled (the maximum of a
/// beat's trigonometric content is underestimated by at most `1 − cos(π/16)`, 2 %).
const NESTED_BANDWIDTH_SAMPLES: usize = 16;

/// Points of the tail at which a nested tail's bandwidths are sampled.
const ARC_SAMPLES: usize = 9;

/// The four `static` arrays (phases, sines, cosines, weights) of a periodic rule, with the given names.
fn rule_statics(rule: &quadrature::OwnedPeriodicRule, names: [&str; 4]) -> TokenStream {
    let len = Literal::usize_unsuffixed(rule.phase.len());
    let mut out = TokenStream::new();
    for (name, values) in names.iter().zip([&rule.phase, &rule.sin, &rule.cos, &rule.weight]) {
        let (name, values) = (ident(name), values.iter().map(|&x| float_lit(x)));
        out.extend(quote!(static #name: [f64; #len] = [#(#values),*];));
    }
    out
}

/// Phases at which the bandwidths of a tangent-angle tail are sampled.
const BANDWIDTH_SAMPLES: usize = 32;

/// The DAG nodes of a nested tail (see `derive::NestedTail`).
struct NestedDag {
    /// Symbol names of the cumulative integrals (`tail_ix`, ...), in order.
    names: Vec<String>,
    /// Their integrands at a prelude node (scope `Node`).
    integrands: Vec<usize>,
    /// `sin φ`, `cos φ` at a prelude node.
    sin_phi: usize,
    cos_phi: usize,
    /// `φ̇` at a prelude node, where the coefficients use it (`tail_phidot`).
    phidot: Option<usize>,
}

impl NestedDag {
    fn roots(&self) -> Vec<usize> {
        self.integrands.iter().copied().chain([self.sin_phi, self.cos_phi]).chain(self.phidot).collect()
    }
}

/// Inputs and prelude nodes of a nested tail: `a` at the prelude's nodes; the
/// integrals and `sin φ`, `cos φ` as inputs of the density loop (read from the
/// prelude's arrays) and, with `_tip`, of the tip terms (the integrals over the
/// whole tail, and the angle at `a = L`).
fn nested_dag(dag: &mut Dag, tail: &crate::derive::NestedTail, uses_phidot: bool) -> NestedDag {
    dag.input(ARC, "a", Scope::Arc0);
    let mut names = Vec::new();
    let mut integrands = Vec::new();
    for (name, integrand) in &tail.integrals {
        dag.input(name, name, Scope::Arc);
        let tip = format!("{name}_tip");
        dag.input(&tip, &tip, Scope::Tip);
        integrands.push(dag.add_atom(integrand.as_view()));
        names.push(name.clone());
    }
    for name in ["tail_sin", "tail_cos"] {
        dag.input(name, name, Scope::Arc);
    }
    let sin_phi = dag.add_atom(tail.phi.sin().as_view());
    let cos_phi = dag.add_atom(tail.phi.cos().as_view());
    let sin_tip = dag.add_atom(tail.phi_tip.sin().as_view());
    let cos_tip = dag.add_atom(tail.phi_tip.cos().as_view());
    dag.alias("tail_sin_tip", sin_tip);
    dag.alias("tail_cos_tip", cos_tip);
    let phidot = uses_phidot.then(|| {
        dag.input("tail_phidot", "tail_phidot", Scope::Arc);
        dag.add_atom(tail.phidot.as_view())
    });
    NestedDag { names, integrands, sin_phi, cos_phi, phidot }
}

/// The scratch arrays and the body of a time node of a nested tail: the prelude
/// evaluates the integrands at the tail nodes; in each panel of the composite rule
/// an integration matrix gives the cumulative integrals from the panel's start,
/// the panels before add theirs, and the Gauss weights give those over the whole
/// tail; then the tip terms, and the density loop reading the integrals at its node.
fn nested_loop(
    em: &Emitter<'_>,
    needed: &[bool],
    tail: &NestedDag,
    (time_acc, arc_acc, dens_to_acc): (&TokenStream, &TokenStream, &TokenStream),
    nout: &Literal,
) -> (TokenStream, TokenStream) {
    let nf = Literal::usize_unsuffixed(tail.names.len());
    // what depends on the node but not on time: computed once per node, kept in `pre`
    // (a structure of special functions is kept by its fields)
    let kept: Vec<usize> = (0..needed.len())
        .filter(|&i| needed[i] && em.bound[i] && em.dag.scope[i] == Scope::Arc0)
        .filter(|&i| !matches!(em.dag.nodes[i], Node::Chord(_) | Node::Chord2(_) | Node::Sinc(_)))
        .collect();
    let npre = Literal::usize_unsuffixed(kept.len());
    let arc0_lets = em.lets(Scope::Arc0, needed);
    let mut keep = TokenStream::new();
    let mut load = TokenStream::new();
    for (k, &i) in kept.iter().enumerate() {
        let (kk, name) = (Literal::usize_unsuffixed(k), Emitter::name(i));
        keep.extend(quote!(pre[#kk * n + node] = #name;));
        load.extend(quote!(let #name = pre[#kk * n + node];));
    }
    let node_lets = em.lets(Scope::Node, needed);
    let tip_lets = em.lets(Scope::Tip, needed);
    let arc_lets = em.lets(Scope::Arc, needed);
    let stores: Vec<TokenStream> = tail
        .integrands
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let (kk, e) = (Literal::usize_unsuffixed(k), em.bare(f));
            quote!(f[#kk * n + node] = #e;)
        })
        .collect();
    let (sp, cp) = (em.bare(tail.sin_phi), em.bare(tail.cos_phi));
    let (phidot_store, phidot_load, phidot_scratch) = match tail.phidot {
        Some(pd) => {
            let e = em.bare(pd);
            (
                quote!(phidot[node] = #e;),
                quote!(let tail_phidot = phidot[i];),
                quote!(let mut phidot = vec![0.0f64; n];),
            )
        }
        None => (quote!(), quote!(), quote!()),
    };
    let mut tip_inputs = TokenStream::new();
    let mut arc_inputs = TokenStream::new();
    for (k, name) in tail.names.iter().enumerate() {
        let kk = Literal::usize_unsuffixed(k);
        let (id, tip) = (ident(name), ident(&format!("{name}_tip")));
        tip_inputs
            .extend(quote!(let #tip = length * crate::quadrature::dot(gauss.weight, &f[#kk * n..(#kk + 1) * n]);));
        arc_inputs.extend(quote!(let #id = q[#kk * n + i];));
    }
    let scratch = quote! {
        // the nested integrals: integrands and cumulative integrals at the tail nodes,
        // panel by panel (`gauss` is a composite rule of `panels` equal panels)
        let n = gauss.node.len();
        let panels = gauss.panels.max(1);
        let m = n / panels;
        let cumulative = crate::quadrature::cumulative_matrix(m);
        let panel = length / panels as f64;
        let mut f = vec![0.0f64; #nf * n];
        let mut q = vec![0.0f64; #nf * n];
        let mut sphi = vec![0.0f64; n];
        let mut cphi = vec![0.0f64; n];
        #phidot_scratch
        let mut pre = vec![0.0f64; #npre * n];
        for node in 0..n {
            let a = length * gauss.node[node];
            #arc0_lets
            #keep
        }
    };
    let body = quote! {
        for node in 0..n {
            let a = length * gauss.node[node];
            #load
            #node_lets
            #(#stores)*
            sphi[node] = #sp;
            cphi[node] = #cp;
            #phidot_store
        }
        crate::quadrature::cumulate::<#nf>(&f, &mut q, cumulative, gauss.weight, (m, panels, panel, length));
        #tip_inputs
        #tip_lets
        #time_acc
        let mut dens = [0.0f64; #nout];
        for i in 0..n {
            let w = gauss.weight[i];
            #arc_inputs
            let tail_sin = sphi[i];
            let tail_cos = cphi[i];
            #phidot_load
            #arc_lets
            #arc_acc
        }
        let wl = wt * length;
        #dens_to_acc
    };
    (scratch, body)
}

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
    let gauss_arg = if needs_gauss { quote!(gauss) } else { quote!(_gauss) };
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
        pub fn #name(x: &[f64; NPARAMS], time: &PeriodicRule<'_>, #gauss_arg: &GaussRule<'_>) -> [f64; #nout] {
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

#[cfg(test)]
mod tests {
    //! The factoring of sums, on hand-built DAGs (no symbolica: these run in the
    //! ordinary, multi-threaded test harness).
    use super::*;

    fn eval(dag: &Dag, i: usize, env: &HashMap<&str, f64>) -> f64 {
        match &dag.nodes[i] {
            Node::Const(b) => f64::from_bits(*b),
            Node::Input(n) => env[n.as_str()],
            Node::Add(ch) => ch.iter().map(|&c| eval(dag, c, env)).sum(),
            Node::Mul(ch) => ch.iter().map(|&c| eval(dag, c, env)).product(),
            Node::Powi(b, k) => eval(dag, *b, env).powi(*k),
            other => panic!("not used here: {other:?}"),
        }
    }

    fn multiplications(dag: &Dag, root: usize) -> usize {
        let needed = reachable(dag, &[root]);
        (0..dag.nodes.len())
            .filter(|&i| needed[i])
            .map(|i| match &dag.nodes[i] {
                Node::Mul(ch) => ch.len() - 1,
                Node::Powi(_, k) => k.unsigned_abs() as usize / 2 + 1,
                _ => 0,
            })
            .sum()
    }

    /// `x`, `y`, `a` of scopes params, time, arc.
    fn inputs() -> (Dag, [usize; 3]) {
        let mut dag = Dag::default();
        let x = dag.input("x", "x", Scope::Params);
        let y = dag.input("y", "y", Scope::Time);
        let a = dag.input("a", "a", Scope::Arc);
        (dag, [x, y, a])
    }

    fn naive_mul(dag: &mut Dag, f: &[usize]) -> usize {
        let mut ch = f.to_vec();
        ch.sort_unstable();
        dag.combine(Node::Mul(ch.clone()), &ch)
    }

    #[test]
    fn sums_are_nested_with_fewer_products_and_the_same_value() {
        let (mut dag, [x, y, a]) = inputs();
        let two = dag.constant(2.0);
        let a2 = dag.combine(Node::Powi(a, 2), &[a]);
        // 2·x·y·a² + x·y·a + 2·y·a² + x·a: expanded, as the derivation delivers it
        let terms = [
            naive_mul(&mut dag, &[two, x, y, a2]),
            naive_mul(&mut dag, &[x, y, a]),
            naive_mul(&mut dag, &[two, y, a2]),
            naive_mul(&mut dag, &[x, a]),
        ];
        let mut naive = terms.to_vec();
        naive.sort_unstable();
        let flat = dag.combine(Node::Add(naive.clone()), &naive);
        let nested = dag.sum(terms.to_vec());
        for (xv, yv, av) in [(0.3, -1.7, 2.5), (1.1, 0.2, -0.4), (-3.0, 5.0, 0.125)] {
            let env: HashMap<&str, f64> = [("x", xv), ("y", yv), ("a", av)].into();
            let (want, got) = (eval(&dag, flat, &env), eval(&dag, nested, &env));
            assert!((want - got).abs() <= 1e-14 * want.abs().max(1.0), "{want} vs {got}");
        }
        let (before, after) = (multiplications(&dag, flat), multiplications(&dag, nested));
        assert!(after < before, "{after} multiplications after factoring, {before} before");
        // every term shares `a`: the result is a product with `a` outside
        match &dag.nodes[nested] {
            Node::Mul(ch) => assert!(ch.contains(&a), "{:?}", dag.nodes[nested]),
            other => panic!("expected a product, got {other:?}"),
        }
    }

    #[test]
    fn partial_sums_of_a_lower_scope_stay_their_own_node() {
        let (mut dag, [x, y, a]) = inputs();
        let two = dag.constant(2.0);
        // x·y + 2·x (time and params) + x·a (arc): the x·y + 2·x part must stay
        // one node of time scope, computed outside the tail loop
        let terms = vec![naive_mul(&mut dag, &[x, y]), naive_mul(&mut dag, &[two, x]), naive_mul(&mut dag, &[x, a])];
        let s = dag.sum(terms);
        assert_eq!(dag.scope[s], Scope::Arc);
        let Node::Add(parts) = &dag.nodes[s] else { panic!("expected a sum, got {:?}", dag.nodes[s]) };
        assert!(
            parts.iter().any(|&p| dag.scope[p] == Scope::Time),
            "no hoistable time-scope part in {:?}",
            parts.iter().map(|&p| (&dag.nodes[p], dag.scope[p])).collect::<Vec<_>>()
        );
    }
}
