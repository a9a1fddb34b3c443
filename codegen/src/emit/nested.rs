//! Nested tails (a tangent angle without a closed-form centreline): the cumulative
//! integrals at every tail node by a spectral integration matrix, and the loops
//! they are emitted in.

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use symbolica::atom::AtomCore;

use crate::symbols::ARC;

use super::expr::*;

/// The DAG nodes of a nested tail (see `derive::NestedTail`).
pub(super) struct NestedDag {
    /// Symbol names of the cumulative integrals (`tail_ix`, ...), in order.
    pub(super) names: Vec<String>,
    /// Their integrands at a prelude node (scope `Node`).
    pub(super) integrands: Vec<usize>,
    /// `sin φ`, `cos φ` at a prelude node.
    pub(super) sin_phi: usize,
    pub(super) cos_phi: usize,
    /// `φ̇` at a prelude node, where the coefficients use it (`tail_phidot`).
    pub(super) phidot: Option<usize>,
    /// Whether the angle comes from the caller's table.
    pub(super) tabulated: bool,
}

impl NestedDag {
    pub(super) fn roots(&self) -> Vec<usize> {
        self.integrands.iter().copied().chain([self.sin_phi, self.cos_phi]).chain(self.phidot).collect()
    }
}

/// Inputs and prelude nodes of a nested tail: `a` at the prelude's nodes; the
/// integrals and `sin φ`, `cos φ` as inputs of the density loop (read from the
/// prelude's arrays) and, with `_tip`, of the tip terms (the integrals over the
/// whole tail, and the angle at `a = L`).
pub(super) fn nested_dag(dag: &mut Dag, tail: &crate::derive::NestedTail, uses_phidot: bool) -> NestedDag {
    dag.input(ARC, "a", Scope::Arc0);
    if tail.tabulated {
        // the caller's table: φ and its phase derivatives at a node, φ at the tip
        let [phi, phis, phiss, tip] = crate::derive::TABULATED;
        for name in [phi, phis, phiss] {
            dag.input(name, name, Scope::Node);
        }
        dag.input(tip, tip, Scope::Time);
    }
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
    NestedDag { names, integrands, sin_phi, cos_phi, phidot, tabulated: tail.tabulated }
}

/// The scratch arrays and the body of a time node of a nested tail: the prelude
/// evaluates the integrands at the tail nodes; in each panel of the composite rule
/// an integration matrix gives the cumulative integrals from the panel's start,
/// the panels before add theirs, and the Gauss weights give those over the whole
/// tail; then the tip terms, and the density loop reading the integrals at its node.
pub(super) fn nested_loop(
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
    // a tabulated angle comes with its own rule (`tail`), an integration matrix
    // and the angle at its nodes; an expression's tail rule is `gauss`
    let rule = if tail.tabulated { quote!(tail) } else { quote!(gauss) };
    let mut tip_inputs = TokenStream::new();
    let mut arc_inputs = TokenStream::new();
    for (k, name) in tail.names.iter().enumerate() {
        let kk = Literal::usize_unsuffixed(k);
        let (id, tip) = (ident(name), ident(&format!("{name}_tip")));
        tip_inputs
            .extend(quote!(let #tip = length * crate::quadrature::dot(#rule.weight, &f[#kk * n..(#kk + 1) * n]);));
        arc_inputs.extend(quote!(let #id = q[#kk * n + i];));
    }
    // the rule's integration: a composite Gauss rule's panels by the spectral
    // integration matrix, or the table's own matrix; a table also gives the angle
    let (setup, pre_attr, reads, cumulate) = if tail.tabulated {
        (
            quote!(assert_eq!(tail.phi.len(), n * time.phase.len(), "a table of the angle at every time node and tail node");),
            quote!(#[allow(unused_mut)]),
            quote! {
                let tab_phi = tail.phi[j * n + node];
                let tab_phis = tail.phis[j * n + node];
                let tab_phiss = tail.phiss[j * n + node];
            },
            quote!(tail.cumulate::<#nf>(&f, &mut q, length);),
        )
    } else {
        (
            quote! {
                let panels = gauss.panels.max(1);
                let m = n / panels;
                let cumulative = crate::quadrature::cumulative_matrix(m);
                let panel = length / panels as f64;
            },
            quote!(),
            quote!(),
            quote!(crate::quadrature::cumulate::<#nf>(&f, &mut q, cumulative, gauss.weight, (m, panels, panel, length));),
        )
    };
    let scratch = quote! {
        // the nested integrals: integrands and cumulative integrals at the tail nodes
        let n = #rule.node.len();
        #setup
        let mut f = vec![0.0f64; #nf * n];
        let mut q = vec![0.0f64; #nf * n];
        let mut sphi = vec![0.0f64; n];
        let mut cphi = vec![0.0f64; n];
        #phidot_scratch
        #pre_attr
        let mut pre = vec![0.0f64; #npre * n];
        for node in 0..n {
            let a = length * #rule.node[node];
            #arc0_lets
            #keep
        }
    };
    let body = quote! {
        for node in 0..n {
            let a = length * #rule.node[node];
            #reads
            #load
            #node_lets
            #(#stores)*
            sphi[node] = #sp;
            cphi[node] = #cp;
            #phidot_store
        }
        #cumulate
        #tip_inputs
        #tip_lets
        #time_acc
        let mut dens = [0.0f64; #nout];
        for i in 0..n {
            let w = #rule.weight[i];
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
