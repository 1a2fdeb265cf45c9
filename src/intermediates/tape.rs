//! The ordered list of named intermediates (compare egg's `RecExpr`): each entry is an
//! atom in the model's symbols and the names of earlier entries, never expanded into
//! them. Equal definitions share one entry (hash-consing), trivial ones (a number, a
//! symbol, a negated symbol) are not named at all, and partial derivatives are taken
//! through the list by the chain rule (forward mode), each stored once as a further
//! entry.

use std::collections::{HashMap, HashSet};

use symbolica::atom::{Atom, Symbol};

use crate::cas;
use crate::kinematics::Symbols;

/// A set of variables (q, q̇, t by index), as bits.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Deps(Vec<u64>);

impl Deps {
    fn insert(&mut self, i: usize) {
        if self.0.len() <= i / 64 {
            self.0.resize(i / 64 + 1, 0);
        }
        self.0[i / 64] |= 1 << (i % 64);
    }

    /// Whether variable `i` is in the set.
    pub fn contains(&self, i: usize) -> bool {
        self.0.get(i / 64).is_some_and(|w| w & (1 << (i % 64)) != 0)
    }

    /// Adds the variables of `o`.
    pub fn union(&mut self, o: &Deps) {
        if self.0.len() < o.0.len() {
            self.0.resize(o.0.len(), 0);
        }
        for (a, b) in self.0.iter_mut().zip(&o.0) {
            *a |= b;
        }
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.0.iter().all(|w| *w == 0)
    }
}

/// The list of named intermediates of one derivation.
#[derive(Clone, Debug)]
pub struct Tape {
    names: Vec<String>,
    defs: Vec<Atom>,
    symbols: Vec<Symbol>,
    deps: Vec<Deps>,
    index: HashMap<Atom, usize>,
    by_symbol: HashMap<Symbol, usize>,
    partials: HashMap<(usize, usize), Atom>,
    /// The variables: q₀…q_{f−1}, q̇₀…q̇_{f−1}, t.
    vars: Vec<String>,
    var_index: HashMap<Symbol, usize>,
    taken: HashSet<String>,
}

impl Tape {
    /// An empty list for the symbols `s`; `taken` are the model's names, which no
    /// intermediate may take.
    pub fn new(s: &Symbols, taken: impl IntoIterator<Item = String>) -> Tape {
        let vars: Vec<String> = s.q.iter().chain(&s.qd).cloned().chain([s.t.clone()]).collect();
        let var_index = vars.iter().enumerate().map(|(i, v)| (cas::symbol(v), i)).collect();
        let mut taken: HashSet<String> = taken.into_iter().collect();
        taken.extend(vars.iter().cloned());
        taken.extend(s.qdd.iter().cloned());
        Tape {
            names: Vec::new(),
            defs: Vec::new(),
            symbols: Vec::new(),
            deps: Vec::new(),
            index: HashMap::new(),
            by_symbol: HashMap::new(),
            partials: HashMap::new(),
            vars,
            var_index,
            taken,
        }
    }

    /// The number of entries.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there is no entry.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The entries in order: (name, definition).
    pub fn entries(&self) -> impl Iterator<Item = (&str, &Atom)> {
        self.names.iter().map(String::as_str).zip(&self.defs)
    }

    /// The name of entry `i`.
    pub fn name(&self, i: usize) -> &str {
        &self.names[i]
    }

    /// The definition of entry `i`.
    pub fn def(&self, i: usize) -> &Atom {
        &self.defs[i]
    }

    /// The symbol that names entry `i`.
    pub fn symbol(&self, i: usize) -> Symbol {
        self.symbols[i]
    }

    /// The index of variable `name` (q, q̇ or t).
    pub fn var(&self, name: &str) -> usize {
        self.var_index[&cas::symbol(name)]
    }

    /// The entry of a symbol, if it names one.
    pub fn entry_of(&self, s: Symbol) -> Option<usize> {
        self.by_symbol.get(&s).copied()
    }

    /// The variables an entry depends on (through earlier entries too).
    pub fn deps(&self, i: usize) -> &Deps {
        &self.deps[i]
    }

    /// The variables an atom depends on.
    pub fn deps_of(&self, a: &Atom) -> Deps {
        let mut d = Deps::default();
        for s in cas::symbols_in(a) {
            if let Some(&v) = self.var_index.get(&s) {
                d.insert(v);
            } else if let Some(&i) = self.by_symbol.get(&s) {
                d.union(&self.deps[i]);
            }
        }
        d
    }

    /// `a` (expanded) as an entry named after `name`: the same entry for the same
    /// definition; `a` itself when it is a number, a symbol or a negated symbol.
    pub fn bind(&mut self, a: Atom, name: &str) -> Atom {
        let a = cas::expand(&a);
        if cas::is_trivial(&a) {
            return a;
        }
        if let Some(&i) = self.index.get(&a) {
            return Atom::var(self.symbols[i]);
        }
        let mut name = name.to_string();
        while self.taken.contains(&name) {
            name.push('_');
        }
        self.taken.insert(name.clone());
        let sym = cas::symbol(&name);
        let deps = self.deps_of(&a);
        self.by_symbol.insert(sym, self.names.len());
        self.index.insert(a.clone(), self.names.len());
        self.names.push(name);
        self.symbols.push(sym);
        self.deps.push(deps);
        self.defs.push(a);
        Atom::var(sym)
    }

    /// ∂a/∂v for variable index `v`, through the entries (chain rule), expanded; the
    /// entries' partial derivatives become entries themselves.
    pub fn diff(&mut self, a: &Atom, v: usize) -> Atom {
        let mut terms = vec![cas::d(a, &self.vars[v].clone())];
        let mut inner: Vec<usize> =
            cas::symbols_in(a).into_iter().filter_map(|s| self.by_symbol.get(&s).copied()).collect();
        inner.sort_unstable();
        for i in inner {
            if !self.deps[i].contains(v) {
                continue;
            }
            let p = self.partial(i, v);
            if !p.is_zero() {
                terms.push(cas::d(a, &self.names[i].clone()) * p);
            }
        }
        cas::expand(&cas::sum(terms))
    }

    /// ∂(entry i)/∂v, stored.
    fn partial(&mut self, i: usize, v: usize) -> Atom {
        if let Some(p) = self.partials.get(&(i, v)) {
            return p.clone();
        }
        let def = self.defs[i].clone();
        let d = self.diff(&def, v);
        let name = format!("d{}_d{}", self.names[i], self.vars[v]);
        let p = self.bind(d, &name);
        self.partials.insert((i, v), p.clone());
        p
    }

    /// `a` with every entry substituted, last to first: the fully expanded form (for
    /// checks on small models; it grows exponentially on long chains).
    pub fn substitute_all(&self, a: &Atom) -> Atom {
        let mut out = a.clone();
        for i in (0..self.len()).rev() {
            if cas::contains(&out, &self.names[i]) {
                out = cas::subs(&out, &[(self.names[i].clone(), self.defs[i].clone())]);
            }
        }
        cas::expand(&out)
    }
}
