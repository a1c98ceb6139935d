//! Checking the world entries of thesis ch. 6: `field` blocks (known keys with their units,
//! `border` one of its names, no field declared twice), `deposit` (a declared field, a plain
//! amount, a truth-valued condition over the robot or a transition that exists), `box`
//! (lengths and an angle), `items` (sites that exist, a truth-valued path rule) and sites
//! placed `at distance d angle a from other`.

use super::{Inferer, Want};
use crate::ast::{BoxSpec, Deposit, DepositTrigger, FieldDecl, Items, World};
use crate::diagnostic::{Diagnostic, suggest};
use crate::ir::catalogue::field::{BORDER_KEY, BORDERS, SETTINGS};
use crate::units::Dim;

impl Inferer<'_> {
    pub(super) fn world_parts(&mut self, w: &World) {
        for (k, f) in w.fields.iter().enumerate() {
            if let Some(first) = w.fields[..k].iter().find(|g| g.name.node == f.name.node) {
                self.errors.push(
                    Diagnostic::error(
                        "SW023",
                        format!("field `{}` is declared twice", f.name.node),
                    )
                    .at(f.name.span, "second declaration")
                    .at(first.name.span, "first here")
                    .help("give each field its own name"),
                );
            }
            self.field(f);
        }
        for d in &w.deposits {
            self.deposit(w, d);
        }
        for b in &w.boxes {
            self.wall_box(b);
        }
        if let Some(items) = &w.items {
            self.items(w, items);
        }
        for site in &w.sites {
            if let Some(about) = &site.about {
                self.site_named(w, about, "a site to place others about");
            }
        }
    }

    fn field(&mut self, f: &FieldDecl) {
        for a in &f.entries {
            if a.name.node == BORDER_KEY {
                self.border(a);
                continue;
            }
            match SETTINGS.iter().find(|s| s.name == a.name.node) {
                Some(s) => {
                    let what = format!("a field's `{}`", s.name);
                    self.constant(&a.value, Want::Num(s.dim), &what);
                }
                None => {
                    let keys = SETTINGS.iter().map(|s| s.name).chain([BORDER_KEY]);
                    let mut d = Diagnostic::error(
                        "SW023",
                        format!("`{}` is not a key of a field", a.name.node),
                    )
                    .at(a.name.span, "unknown key");
                    let list = keys.clone().collect::<Vec<_>>().join(", ");
                    d = match suggest(&a.name.node, keys) {
                        Some(s) => d.help(format!("did you mean `{s}`? the keys are: {list}")),
                        None => d.help(format!("the keys are: {list}")),
                    };
                    self.errors.push(d);
                }
            }
        }
    }

    /// `border = frozen` or `border = closed`.
    fn border(&mut self, a: &crate::ast::Assign) {
        let given = match &a.value.node {
            crate::ast::ExprKind::Name(n) => n.as_str(),
            _ => "",
        };
        if BORDERS.contains(&given) {
            return;
        }
        let mut d = Diagnostic::error("SW023", "a field's border is `frozen` or `closed`")
            .at(a.value.span, "not a border policy");
        if let Some(s) = suggest(given, BORDERS.iter().copied()) {
            d = d.help(format!("did you mean `{s}`?"));
        } else {
            d = d.help("`frozen`: the outermost cells never change (the thesis's code); `closed`: nothing flows across the edge");
        }
        self.errors.push(d);
    }

    fn deposit(&mut self, w: &World, d: &Deposit) {
        if !w.fields.iter().any(|f| f.name.node == d.field.node) {
            let names = w.fields.iter().map(|f| f.name.node.as_str());
            let mut e = Diagnostic::error(
                "SW023",
                format!("`{}` is not a field of this experiment", d.field.node),
            )
            .at(d.field.span, "unknown field");
            e = match suggest(&d.field.node, names) {
                Some(s) => e.help(format!("did you mean `{s}`?")),
                None => e.help("declare it with `field NAME { ... }`"),
            };
            self.errors.push(e);
        }
        self.constant(&d.amount, Want::Num(Dim::NONE), "the amount deposited");
        match &d.trigger {
            DepositTrigger::While(c) => {
                self.expect(c, Want::Bool, "a deposit condition");
            }
            DepositTrigger::On(t) => self.transition_named(t),
        }
    }

    /// `deposit ... on T`: T is a transition of some behaviour.
    fn transition_named(&mut self, t: &crate::ast::Ident) {
        let transitions = || {
            self.m
                .behaviours
                .iter()
                .flat_map(|b| &b.transitions)
                .map(|t| t.name.node.as_str())
        };
        if transitions().any(|n| n == t.node) {
            self.used.insert(t.node.clone());
            return;
        }
        let mut e = Diagnostic::error("SW023", format!("`{}` is not a transition", t.node))
            .at(t.span, "unknown transition");
        e = match suggest(&t.node, transitions()) {
            Some(s) => e.help(format!("did you mean `{s}`?")),
            None => e.help("`deposit ... on T` deposits each time a robot takes transition T"),
        };
        self.errors.push(e);
    }

    fn wall_box(&mut self, b: &BoxSpec) {
        let length = Want::Num(Dim::LENGTH);
        self.constant(&b.centre.0, length, "a box's centre x");
        self.constant(&b.centre.1, length, "a box's centre y");
        self.constant(&b.size.0, length, "a box's size along its x");
        self.constant(&b.size.1, length, "a box's size along its y");
        if let Some(yaw) = &b.yaw {
            self.constant(
                yaw,
                Want::Num(Dim::NONE),
                "a box's yaw (an angle: `90 deg`)",
            );
        }
    }

    fn items(&mut self, w: &World, items: &Items) {
        let source = crate::ast::SpeciesRef {
            name: items.source.clone(),
            indices: vec![],
            span: items.source.span,
        };
        self.site_named(w, &source, "the sources of items");
        let depot = crate::ast::SpeciesRef {
            name: items.depot.clone(),
            indices: vec![],
            span: items.depot.span,
        };
        self.site_named(w, &depot, "the depot");
        if let Some((_, c)) = &items.paths {
            self.expect(c, Want::Bool, "who counts on a path");
        }
    }

    /// A reference to a declared site (did-you-mean otherwise).
    fn site_named(&mut self, w: &World, r: &crate::ast::SpeciesRef, role: &str) {
        for e in &r.indices {
            self.constant(e, Want::Num(Dim::NONE), "a site index");
        }
        if w.sites.iter().any(|s| s.name.node == r.name.node) {
            return;
        }
        let names = w.sites.iter().map(|s| s.name.node.as_str());
        let mut d = Diagnostic::error(
            "SW023",
            format!("`{}` is not a site of this experiment", r.name.node),
        )
        .at(r.name.span, format!("unknown site ({role})"));
        d = match suggest(&r.name.node, names) {
            Some(s) => d.help(format!("did you mean `{s}`?")),
            None => d.help("declare it with `site NAME at (x, y) radius r quality q`"),
        };
        self.errors.push(d);
    }
}
