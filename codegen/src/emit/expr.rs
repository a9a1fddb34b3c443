//! The expression DAG of the emitted code: every shared subexpression one node,
//! each node's loop scope (parameters → time node → tail node) for hoisting, sums
//! in nested (multivariate Horner) form, and the emission of nodes as `let`
//! bindings of plain Rust.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use symbolica::atom::AtomView;
use symbolica::coefficient::CoefficientView;

use crate::derive::Derivation;
use crate::gait::Gait;
use crate::symbols::{ddot_name, dot_name, CHORD2_FUNCTIONS, CHORD_FUNCTIONS, OMEGA0, PHASE, SINC_FUNCTIONS};

/// Scope of a value: where in the loop nest it can first be computed. `Tip`,
/// `Node` and `Arc` are siblings inside a time node (a value never combines two
/// of them): the tip terms after the tail's integrals, the prelude over the tail
/// nodes of a nested tail (its angle and the integrands of its cumulative
/// integrals), and the density loop over the tail nodes. `Arc0` is what depends on
/// a nested tail's node but not on time, computed once per node before the time
/// loop; with a value of `Time` it makes one of `Node` ([`join_scopes`]). The order is that
/// of hoisting: a child of a lower scope than its parent is bound outside the parent's loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(super) enum Scope {
    Params,
    Time,
    Tip,
    Arc0,
    Node,
    Arc,
}

/// The scope of a value computed from values of scopes `a` and `b`.
pub(super) fn join_scopes(a: Scope, b: Scope) -> Scope {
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
pub(super) enum Node {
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
pub(super) struct Dag {
    pub(super) nodes: Vec<Node>,
    pub(super) scope: Vec<Scope>,
    pub(super) index: HashMap<Node, usize>,
    pub(super) inputs: HashMap<String, (usize, Scope)>,
}

impl Dag {
    pub(super) fn intern(&mut self, node: Node, scope: Scope) -> usize {
        if let Some(&i) = self.index.get(&node) {
            return i;
        }
        let i = self.nodes.len();
        self.nodes.push(node.clone());
        self.scope.push(scope);
        self.index.insert(node, i);
        i
    }

    pub(super) fn input(&mut self, name: &str, rust: &str, scope: Scope) -> usize {
        let id = self.intern(Node::Input(rust.to_string()), scope);
        self.inputs.insert(name.to_string(), (id, scope));
        id
    }

    pub(super) fn alias(&mut self, name: &str, id: usize) {
        let s = self.scope[id];
        self.inputs.insert(name.to_string(), (id, s));
    }

    pub(super) fn constant(&mut self, x: f64) -> usize {
        self.intern(Node::Const(x.to_bits()), Scope::Params)
    }

    pub(super) fn combine(&mut self, node: Node, children: &[usize]) -> usize {
        let scope = children.iter().map(|&c| self.scope[c]).fold(Scope::Params, join_scopes);
        self.intern(node, scope)
    }

    pub(super) fn add_atom(&mut self, v: AtomView<'_>) -> usize {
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
    pub(super) fn sum(&mut self, terms: Vec<usize>) -> usize {
        let lists = terms.into_iter().map(|t| self.factors_of(t)).collect();
        self.sum_of_products(lists)
    }

    /// [`Self::sum`] of products given as multisets of factors.
    pub(super) fn sum_of_products(&mut self, terms: Vec<Vec<usize>>) -> usize {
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
    pub(super) fn factors_of(&self, t: usize) -> Vec<usize> {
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
    pub(super) fn horner(&mut self, mut terms: Vec<Vec<usize>>) -> usize {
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
    pub(super) fn product(&mut self, factors: Vec<usize>) -> usize {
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
    pub(super) fn add_nodes(&mut self, parts: Vec<usize>) -> usize {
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

pub(super) fn number(c: CoefficientView<'_>) -> f64 {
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
pub(super) fn join(parts: Vec<TokenStream>, op: TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, p) in parts.into_iter().enumerate() {
        if i > 0 {
            out.extend(op.clone());
        }
        out.extend(p);
    }
    out
}

pub(super) fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

pub(super) struct Emitter<'d> {
    pub(super) dag: &'d Dag,
    pub(super) bound: Vec<bool>,
}

impl<'d> Emitter<'d> {
    pub(super) fn name(i: usize) -> Ident {
        ident(&format!("t{i}"))
    }

    /// Expression for node `i` at `scope` (inline unless bound).
    pub(super) fn expr(&self, i: usize) -> TokenStream {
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
    pub(super) fn bare(&self, i: usize) -> TokenStream {
        if self.bound[i] {
            let n = Self::name(i);
            return quote!(#n);
        }
        self.body(i)
    }

    pub(super) fn body(&self, i: usize) -> TokenStream {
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
    pub(super) fn lets(&self, scope: Scope, needed: &[bool]) -> TokenStream {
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
pub(super) fn base_dag(gait: &Gait, der: &Derivation) -> (Dag, Vec<Ident>, Vec<usize>) {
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
pub(super) fn reachable(dag: &Dag, roots: &[usize]) -> Vec<bool> {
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

pub(super) fn children(node: &Node) -> Vec<usize> {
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
pub(super) fn input_lets(dag: &Dag, needed: &[bool], rule: TokenStream) -> (TokenStream, TokenStream) {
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
    if uses(crate::derive::TABULATED[3]) {
        time.extend(quote!(let tab_phi_tip = tail.phi_tip[j];));
    }
    if uses("cos_s") {
        time.extend(quote!(let cos_s = #rule.cos[j];));
    }
    (derived, time)
}

#[cfg(test)]
mod tests {
    //! The factoring of sums, on hand-built DAGs (no symbolica: these run in the
    //! ordinary, multi-threaded test harness).
    use super::*;

    pub(super) fn eval(dag: &Dag, i: usize, env: &HashMap<&str, f64>) -> f64 {
        match &dag.nodes[i] {
            Node::Const(b) => f64::from_bits(*b),
            Node::Input(n) => env[n.as_str()],
            Node::Add(ch) => ch.iter().map(|&c| eval(dag, c, env)).sum(),
            Node::Mul(ch) => ch.iter().map(|&c| eval(dag, c, env)).product(),
            Node::Powi(b, k) => eval(dag, *b, env).powi(*k),
            other => panic!("not used here: {other:?}"),
        }
    }

    pub(super) fn multiplications(dag: &Dag, root: usize) -> usize {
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
    pub(super) fn inputs() -> (Dag, [usize; 3]) {
        let mut dag = Dag::default();
        let x = dag.input("x", "x", Scope::Params);
        let y = dag.input("y", "y", Scope::Time);
        let a = dag.input("a", "a", Scope::Arc);
        (dag, [x, y, a])
    }

    pub(super) fn naive_mul(dag: &mut Dag, f: &[usize]) -> usize {
        let mut ch = f.to_vec();
        ch.sort_unstable();
        dag.combine(Node::Mul(ch.clone()), &ch)
    }

    #[test]
    pub(super) fn sums_are_nested_with_fewer_products_and_the_same_value() {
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
    pub(super) fn partial_sums_of_a_lower_scope_stay_their_own_node() {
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
