//! The `bandwidths` function of a tangent-angle tail, from which the runtime
//! sizes its quadrature rules at each parameter point, and the rules' statics.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::derive::{Bandwidth, Derivation};
use crate::gait::Gait;
use crate::quadrature;
use crate::symbols::ARC;

use super::expr::*;

/// Which nodes get a name: every needed non-trivial one (the function is small and
/// runs once per call, so nothing is inlined for size).
fn every_needed_node(dag: &Dag, needed: &[bool]) -> Vec<bool> {
    dag.nodes.iter().zip(needed).map(|(n, &need)| need && !matches!(n, Node::Const(_) | Node::Input(_))).collect()
}

/// The `bandwidths` function of a tangent-angle tail. Affine tangents: the largest
/// `|φ1·L|` and `|∂φ/∂s|` (base and tip) over the sample phases. Nested tails: over
/// the sample phases and [`ARC_SAMPLES`] points of the tail, the largest `|∂φ/∂s|`
/// (time), and the largest `|∂φ/∂a|·L` plus, over the rate sources `r`, the largest
/// `L·max|∂³φ/∂r∂a²| / max|∂²φ/∂r∂a|` (how fast the velocity integrands oscillate
/// along the tail: for a travelling wave, its wave number) (tail).
pub(super) fn emit_bandwidths(gait: &Gait, der: &Derivation, bw: &Bandwidth) -> TokenStream {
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
            let em = Emitter { dag: &dag, bound: every_needed_node(&dag, &needed) };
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
            let em = Emitter { dag: &dag, bound: every_needed_node(&dag, &needed) };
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
pub(super) const NESTED_BANDWIDTH_SAMPLES: usize = 16;

/// Points of the tail at which a nested tail's bandwidths are sampled.
pub(super) const ARC_SAMPLES: usize = 9;

/// The four `static` arrays (phases, sines, cosines, weights) of a periodic rule, with the given names.
pub(super) fn rule_statics(rule: &quadrature::OwnedPeriodicRule, names: [&str; 4]) -> TokenStream {
    let len = Literal::usize_unsuffixed(rule.phase.len());
    let mut out = TokenStream::new();
    for (name, values) in names.iter().zip([&rule.phase, &rule.sin, &rule.cos, &rule.weight]) {
        let (name, values) = (ident(name), values.iter().map(|&x| float_lit(x)));
        out.extend(quote!(static #name: [f64; #len] = [#(#values),*];));
    }
    out
}

/// Phases at which the bandwidths of a tangent-angle tail are sampled.
pub(super) const BANDWIDTH_SAMPLES: usize = 32;
