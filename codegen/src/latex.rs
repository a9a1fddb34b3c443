//! Rendering of symbolic results as LaTeX inside Markdown.

use symbolica::atom::{Atom, AtomView};
use symbolica::coefficient::CoefficientView;

use crate::derive::{Coefficient, Derivation};
use crate::gait::Gait;
use crate::symbols::{self, dot_name, symbol_latex};

fn is_negative_term(v: AtomView<'_>) -> bool {
    match v {
        AtomView::Num(n) => matches!(n.get_coeff_view(), CoefficientView::Natural(k, _, 0, _) if k < 0),
        AtomView::Mul(m) => m.iter().any(is_negative_term),
        _ => false,
    }
}

/// LaTeX for an atom.
pub fn to_latex(v: AtomView<'_>, rates: &[String]) -> String {
    match v {
        AtomView::Num(n) => match n.get_coeff_view() {
            CoefficientView::Natural(k, 1, 0, _) => k.to_string(),
            CoefficientView::Natural(k, d, 0, _) if k < 0 => format!("-\\tfrac{{{}}}{{{d}}}", -k),
            CoefficientView::Natural(k, d, 0, _) => format!("\\tfrac{{{k}}}{{{d}}}"),
            other => format!("{other:?}"),
        },
        AtomView::Var(x) => symbol_latex(x.get_symbol().get_stripped_name(), rates),
        AtomView::Fun(f) => {
            let name = f.get_symbol().get_stripped_name().to_string();
            let name = name.as_str();
            let arg = to_latex(f.get(0), rates);
            let head = match name {
                "sin" => "\\sin".to_string(),
                "cos" => "\\cos".to_string(),
                "exp" => "\\exp".to_string(),
                "log" => "\\ln".to_string(),
                "sqrt" => return format!("\\sqrt{{{arg}}}"),
                "chsin" => "\\sin".to_string(),
                "chcos" => "\\cos".to_string(),
                "chc0" => "C_0".to_string(),
                "chs0" => "S_0".to_string(),
                "chc1" => "C_1".to_string(),
                "chs1" => "S_1".to_string(),
                "chc2" => "C_2".to_string(),
                "chs2" => "S_2".to_string(),
                "sinc" => "\\operatorname{sinc}".to_string(),
                "sinc1" => "\\operatorname{sinc}'".to_string(),
                "sinc2" => "\\operatorname{sinc}''".to_string(),
                "sinc3" => "\\operatorname{sinc}'''".to_string(),
                other => format!("\\operatorname{{{other}}}"),
            };
            format!("{head}\\left({arg}\\right)")
        }
        AtomView::Pow(p) if crate::symbols::is_euler(p.get_base_exp().0) => {
            format!("\\exp\\left({}\\right)", to_latex(p.get_base_exp().1, rates))
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            let base = to_latex(b, rates);
            let exp = to_latex(e, rates);
            match b {
                AtomView::Fun(_) => {
                    // \sin^2(x)
                    if let Some(pos) = base.find("\\left(") {
                        format!("{}^{{{exp}}}{}", &base[..pos], &base[pos..])
                    } else {
                        format!("{{{base}}}^{{{exp}}}")
                    }
                }
                AtomView::Var(_) => format!("{base}^{{{exp}}}"),
                _ => format!("\\left({base}\\right)^{{{exp}}}"),
            }
        }
        AtomView::Mul(m) => {
            let mut sign = "";
            let mut num = Vec::new();
            let mut coef = String::new();
            for f in m.iter() {
                match f {
                    AtomView::Num(n) => match n.get_coeff_view() {
                        CoefficientView::Natural(k, d, 0, _) => {
                            if k < 0 {
                                sign = "-";
                            }
                            let k = k.abs();
                            coef = if d == 1 {
                                if k == 1 {
                                    String::new()
                                } else {
                                    k.to_string()
                                }
                            } else {
                                format!("\\tfrac{{{k}}}{{{d}}}")
                            };
                        }
                        other => coef = format!("{other:?}"),
                    },
                    AtomView::Add(_) => num.push(format!("\\left({}\\right)", to_latex(f, rates))),
                    _ => num.push(to_latex(f, rates)),
                }
            }
            format!("{sign}{coef}{}{}", if coef.is_empty() { "" } else { "\\," }, num.join("\\,"))
        }
        AtomView::Add(a) => {
            let mut out = String::new();
            for (i, t) in a.iter().enumerate() {
                let s = to_latex(t, rates);
                if i > 0 && !is_negative_term(t) {
                    out.push_str(" + ");
                } else if i > 0 {
                    out.push(' ');
                }
                out.push_str(&s);
            }
            out
        }
    }
}

/// The Markdown page with the 12 coefficient formulas of a gait.
pub fn markdown(gait: &Gait, der: &Derivation, header: &[String], time_nodes: usize, arc_nodes: usize) -> String {
    let rates: Vec<String> = der.sources.iter().map(|t| t.name.clone()).collect();
    let tex = |a: &Atom| to_latex(a.as_view(), &rates);
    let mut md = String::new();
    for h in header {
        md.push_str(&format!("<!-- {h} -->\n"));
    }
    md.push_str(&format!("\n# Balance coefficients of the `{}` gait\n\n{}\n\n", gait.name, gait.description));
    md.push_str("Rendered from the symbolic derivation in `codegen/` (see `docs/derivation.md`). ");
    md.push_str(
        "Both balance equations are multiplied by $2/m$, $m = \\pi\\rho b^2/4$; \
         $\\langle\\cdot\\rangle$ is the average over one period $T_0 = 2\\pi/\\omega_0$, $\\omega_0 = 2\\pi f$; \
         $v = \\omega_1 R$.\n\n",
    );
    md.push_str("$$a_0 + a_1\\omega_1 + a_2\\omega_1^2 + a_3 v + a_4\\omega_1 v + a_5 v^2 = 0,\\qquad A_0 + A_1\\omega_1 + A_2\\omega_1^2 + A_3 v + A_4\\omega_1 v + A_5 v^2 = 0$$\n\n");
    md.push_str("## Gait\n\n");
    for tf in &der.time {
        md.push_str(&format!(
            "- ${} = {}$, $\\quad {} = {}$ with $s = \\omega_0 t$\n",
            symbol_latex(&tf.name, &[]),
            tex(&tf.value),
            symbol_latex(&dot_name(&tf.name), &rates),
            tex(&tf.rate)
        ));
    }
    if der.sources.iter().any(|s| s.name == symbols::PHASE) {
        md.push_str("- the centreline uses the phase $s = \\omega_0 t$ itself, $\\dot s = \\omega_0$\n");
    }
    md.push_str(&format!("- tail length $L_{{\\mathrm{{tail}}}} = {}$\n", tex(&der.length)));
    for (name, e) in &der.kinematics {
        md.push_str(&format!("- ${name} = {}$\n", tex(e)));
    }
    if let Some(tail) = &der.nested {
        md.push_str(
            "\nThe tangent angle is not affine in $a$, so the centreline has no closed form: it is \
             integrated from the tail base, and the coefficients below are written in the integrals\n\n\
             $$X(a) = \\int_0^a \\sin\\varphi(a')\\,da',\\qquad Z(a) = \\int_0^a \\cos\\varphi(a')\\,da',\\qquad \
             x' = X,\\quad z' = -c - Z$$\n",
        );
        let mut xdot = Vec::new();
        let mut zdot = Vec::new();
        for (src, _) in &tail.sources {
            let r = symbol_latex(&src.name, &[]);
            md.push_str(&format!(
                "\n$$U^{{({r})}}_x(a) = \\int_0^a \\frac{{\\partial\\varphi}}{{\\partial {r}}}\\cos\\varphi\\,da',\\qquad \
                 U^{{({r})}}_z(a) = \\int_0^a \\frac{{\\partial\\varphi}}{{\\partial {r}}}\\sin\\varphi\\,da'$$\n"
            ));
            let rd = symbol_latex(&src.rate, &rates);
            xdot.push(format!("{rd}\\,U^{{({r})}}_x"));
            zdot.push(format!("{rd}\\,U^{{({r})}}_z"));
        }
        md.push_str(&format!(
            "\nso that $\\dot x' = {}$ and $\\dot z' = {}$ (the time derivative taken under the integral: the tail is \
             inextensible by construction). $\\sin\\varphi$, $\\cos\\varphi$ and the integrals are at the node $a$ of \
             the tail integral, or, with $(L)$, at the tip. {}\n",
            xdot.join(" + "),
            zdot.join(" + "),
            if tail.tabulated {
                "The angle is tabulated at run time: the generated functions take $\\varphi$, \
                 $\\partial\\varphi/\\partial s$ and $\\partial^2\\varphi/\\partial s^2$ at the nodes of the \
                 caller's rules (`quadrature::TabulatedTail`: nodes, weights and integration matrix along the tail, \
                 the time rule's phases), and integrate to every node by that matrix."
            } else {
                "The generated code evaluates the integrands at the Gauss–Legendre nodes of the tail and the \
                 integrals to every node by the rule's integration matrix (`quadrature::cumulative`; see \
                 `docs/convergence.md`)."
            }
        ));
    } else if der.needs_gauss {
        md.push_str(
            "\nHere $x = \\varphi_1 a$ and $C_k(x) = \\int_0^1 \\sigma^k\\cos(x\\sigma)\\,d\\sigma$, \
             $S_k(x) = \\int_0^1 \\sigma^k\\sin(x\\sigma)\\,d\\sigma$ \
             ($C_0 = \\sin x/x$, $S_0 = (1-\\cos x)/x$, $C_1 = (x\\sin x + \\cos x - 1)/x^2$, $S_1 = (\\sin x - x\\cos x)/x^2$), \
             evaluated by series near $x = 0$ so that nothing cancels when the curvature crosses zero.\n",
        );
    }
    if der.dropped_total_derivatives {
        md.push_str(&format!(
            "\nWith a single time function, every term $h({q})\\,{qd}$ is the exact derivative of $H({q})$ and averages to zero; such terms are dropped.\n",
            q = symbol_latex(&rates[0], &[]),
            qd = symbol_latex(&dot_name(&rates[0]), &rates)
        ));
    }
    if der.nested.as_ref().is_some_and(|t| t.tabulated) {
        md.push_str("\nQuadrature: the caller's rules, with the table (`quadrature::TabulatedTail`).\n");
    } else {
        md.push_str(&format!(
            "\nQuadrature in the generated code: periodic rule with {time_nodes} nodes over the period{}{}.\n",
            if der.time_symmetric {
                " (the time functions depend on $s$ only through $\\sin s$, so $s \\to \\pi - s$ keeps them and \
                 reverses their rates: the terms of odd degree in the rates average to zero and are left out above, \
                 and the even rest is unchanged by the reflection, so the rule is folded onto the half period with \
                 $\\cos s \\ge 0$)"
            } else {
                ""
            },
            if der.needs_gauss {
                format!(", {arc_nodes}-point Gauss–Legendre over the tail")
            } else {
                ", closed-form integrals over the tail".into()
            }
        ));
    }
    for (title, letter, list) in
        [("Force balance (eq. 11)", "a", &der.force[..]), ("Moment balance (eq. 14)", "A", &der.moment[..])]
    {
        md.push_str(&format!("\n## {title}\n\n"));
        coefficient_list(&mut md, "###", letter, list, &monomial_tex, &tex);
    }
    md.push_str(
        "\n## Planar body: the averages with sideslip\n\n\
         A body that may slip sideways moves at $(u, v)$ in its own frame, $u$ across the heading (along $x'$); \
         the tail's velocity is then $V = \\dot p' + \\omega_1 J p' + u\\,e_{x'} + v\\,e_{z'}$. At constant \
         $(\\omega_1, v, u)$ the period averages of the tail's force along the heading, moment about $O'$ and \
         lateral force, $\\tfrac{2}{m}\\langle F_z\\rangle$, $\\tfrac{2}{m}\\langle\\tau\\rangle$ and \
         $\\tfrac{2}{m}\\langle F_x\\rangle = \\langle 2\\omega_1 \\int_0^L w\\,n_z\\,da - w^2 t_x - 2 u_t w\\, n_x \\rangle$ \
         (tail only: the body's drag, damping, inertia and added mass are added by the runtime; \
         `docs/planar.md`), are quadratic in $(\\omega_1, v, u)$: $F_k$, $G_k$, $L_k$ below, with the same \
         terms dropped as above. With $u = 0$, $F_0..F_5$ and $G_0..G_5$ are $a_0..a_5$ and $A_0..A_5$ without \
         the drag and the damping.\n",
    );
    let planar = &der.planar;
    for (title, letter, range) in [
        ("Surge (force along the heading)", "F", 0..10),
        ("Yaw (moment about O')", "G", 10..20),
        ("Sway (lateral force along x')", "L", 20..30),
    ] {
        md.push_str(&format!("\n### {title}\n\n"));
        coefficient_list(&mut md, "####", letter, &planar[range], &planar_monomial_tex, &tex);
    }
    md.push_str(
        "\n### Mean added mass of the tail\n\n\
         The averaged coefficients of $\\dot u$, $\\dot v$, $\\dot\\omega_1$ in the instantaneous force, moment \
         and lateral force ($\\tfrac{2}{m}$ times; the stability of a steady turn uses them).\n\n",
    );
    for (g, letter) in ["F", "G", "L"].iter().enumerate() {
        for (k, rate) in ["\\dot u", "\\dot v", "\\dot\\omega_1"].iter().enumerate() {
            let c = &planar[30 + 3 * g + k];
            md.push_str(&format!("$${letter}_{{{rate}}} = {}$$\n\n", coefficient_body(c, &tex)));
        }
    }
    md
}

/// The formula of one averaged coefficient: `<∫ density da + pointwise> + constant`.
fn coefficient_body(c: &Coefficient, tex: &dyn Fn(&Atom) -> String) -> String {
    if c.is_zero() {
        return "0".into();
    }
    let mut parts = Vec::new();
    if !c.density.is_zero() {
        parts.push(format!("\\int_0^{{L}} \\Big[{}\\Big]\\,da", tex(&c.density)));
    }
    if !c.pointwise.is_zero() {
        parts.push(tex(&c.pointwise));
    }
    let avg =
        if parts.is_empty() { String::new() } else { format!("\\Big\\langle {} \\Big\\rangle", parts.join(" + ")) };
    let cst = if c.constant.is_zero() { String::new() } else { tex(&c.constant) };
    match (avg.is_empty(), cst.is_empty()) {
        (false, false) => format!("{avg} {}{cst}", if cst.starts_with('-') { "" } else { "+ " }),
        (false, true) => avg,
        (true, false) => cst,
        (true, true) => "0".into(),
    }
}

/// A section of coefficients `letter_k`, each with its monomial, formula and size.
fn coefficient_list(
    md: &mut String,
    heading: &str,
    letter: &str,
    list: &[Coefficient],
    monomial: &dyn Fn(usize) -> &'static str,
    tex: &dyn Fn(&Atom) -> String,
) {
    for (k, c) in list.iter().enumerate() {
        md.push_str(&format!("{heading} ${letter}_{k}$ (coefficient of ${}$)\n\n", monomial(k)));
        md.push_str(&format!("${letter}_{k} = {}$$\n\n", coefficient_body(c, tex)).replacen('$', "$$", 1));
        if !c.is_zero() {
            let nterms = symbols::terms(c.density.as_view()).len() + symbols::terms(c.pointwise.as_view()).len();
            md.push_str(&format!("<sub>{nterms} terms</sub>\n\n"));
        }
    }
}

fn planar_monomial_tex(k: usize) -> &'static str {
    ["1", "\\omega_1", "\\omega_1^2", "v", "\\omega_1 v", "v^2", "u", "\\omega_1 u", "v u", "u^2"][k]
}

fn monomial_tex(k: usize) -> &'static str {
    ["1", "\\omega_1", "\\omega_1^2", "v", "\\omega_1 v", "v^2"][k]
}
