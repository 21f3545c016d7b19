//! The code's own rules, checked on its source: every module opens with a `//!` line, no
//! file over 600 lines, no function over 100 lines, and no import cycle between the
//! modules of `src/`, of `controllers/src/` or of the Python extension (`python/rust/`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 600;
const MAX_FN_LINES: usize = 100;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The source without comments and the contents of string and char literals (kept as
/// empty literals), line breaks kept.
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                if b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 2;
        } else if c == b'"' {
            out.push_str("\"\"");
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                if b.get(i) == Some(&b'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == b'\'' && b.get(i + 2) == Some(&b'\'') {
            // A char literal 'x' (a lifetime has no closing quote two bytes on).
            out.push_str("' '");
            i += 3;
        } else if c == b'\'' && b.get(i + 1) == Some(&b'\\') {
            out.push_str("' '");
            i += 2;
            while i < b.len() && b[i] != b'\'' {
                i += 1;
            }
            i += 1;
        } else {
            out.push(c as char);
            i += 1;
        }
    }
    out
}

/// The module path of a file below its crate's `src/` (`mod.rs`, `lib.rs` and `main.rs`
/// name their folder).
fn module_of(src_dir: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src_dir).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// Paths `crate::a::b`, `super::a`, `self::a` (and `use x::{a, b::c}` groups) in `code`,
/// resolved to absolute module paths (each a candidate: the longest module prefix wins).
fn referenced_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let ident = |s: &str| -> usize {
        s.char_indices()
            .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
            .map_or(s.len(), |(i, _)| i)
    };
    let mut out = Vec::new();
    for (at, _) in code.match_indices("::") {
        // The keyword just before this `::`.
        let before = &code[..at];
        let kw_start = before
            .char_indices()
            .rev()
            .find(|(_, c)| !(c.is_alphanumeric() || *c == '_'))
            .map_or(0, |(i, c)| i + c.len_utf8());
        let kw = &before[kw_start..];
        let prev = before[..kw_start].chars().next_back();
        if prev == Some(':') || !matches!(kw, "crate" | "super" | "self") {
            continue;
        }
        let mut base: Vec<String> = match kw {
            "crate" => Vec::new(),
            "self" => module.to_vec(),
            _ => {
                let mut b = module.to_vec();
                b.pop();
                b
            }
        };
        let mut rest = &code[at + 2..];
        while let Some(r) = rest.strip_prefix("super::") {
            base.pop();
            rest = r;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let item = item.trim();
                let n = ident(item);
                if n > 0 {
                    let mut p = base.clone();
                    p.push(item[..n].to_string());
                    if let Some(sub) = item[n..].strip_prefix("::") {
                        let m = ident(sub);
                        if m > 0 {
                            p.push(sub[..m].to_string());
                        }
                    }
                    out.push(p);
                }
            }
            continue;
        }
        let mut p = base;
        while !rest.is_empty() {
            let n = ident(rest);
            if n == 0 {
                break;
            }
            p.push(rest[..n].to_string());
            match rest[n..].strip_prefix("::") {
                Some(r) => rest = r,
                None => break,
            }
        }
        out.push(p);
    }
    out
}

/// The module graph of one crate: which modules each module's code refers to (not
/// counting its own ancestors, which only re-export).
fn module_graph(src_dir: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let files = rust_files(src_dir);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(src_dir, f)).collect();
    let mut graph = BTreeMap::new();
    for f in &files {
        let m = module_of(src_dir, f);
        let code = code_only(&std::fs::read_to_string(f).unwrap());
        let mut edges = BTreeSet::new();
        for p in referenced_paths(&m, &code) {
            let target = (0..=p.len())
                .rev()
                .map(|k| p[..k].to_vec())
                .find(|q| modules.contains(q));
            if let Some(t) = target {
                if t != m && !m.starts_with(&t) {
                    edges.insert(t);
                }
            }
        }
        graph.insert(m, edges);
    }
    graph
}

/// The strongly connected components of more than one module (Tarjan).
fn cycles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        g: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'a Vec<String>, usize>,
        low: BTreeMap<&'a Vec<String>, usize>,
        stack: Vec<&'a Vec<String>>,
        on: BTreeSet<&'a Vec<String>>,
        out: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a Vec<String>) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on.insert(v);
            for w in self.g.get(v).into_iter().flatten() {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut c = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on.remove(w);
                    c.push(w.join("::"));
                    if w == v {
                        break;
                    }
                }
                if c.len() > 1 {
                    c.sort();
                    self.out.push(c);
                }
            }
        }
    }
    let mut t = Tarjan {
        g: graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v) {
            t.visit(v);
        }
    }
    t.out
}

#[test]
fn no_import_cycles_in_src_or_controllers() {
    for dir in ["src", "controllers/src", "python/rust"] {
        let g = module_graph(&root().join(dir));
        assert!(g.len() > 5, "{dir}: found only {} modules", g.len());
        let c = cycles(&g);
        assert!(c.is_empty(), "{dir}: import cycles {c:?}");
    }
}

#[test]
fn the_cycle_check_finds_a_cycle() {
    // Two modules naming each other, as the check reads them.
    let a = vec!["a".to_string()];
    let b = vec!["b".to_string()];
    let mut g = BTreeMap::new();
    let code_a = code_only("use crate::b::Thing; // crate::c is a comment\n");
    let code_b = code_only("use super::{a::Other, b};\nlet s = \"crate::z\";\n");
    for (m, code) in [(&a, &code_a), (&b, &code_b)] {
        let refs: BTreeSet<Vec<String>> = referenced_paths(m, code)
            .into_iter()
            .map(|p| p[..1].to_vec())
            .filter(|p| p != m)
            .collect();
        g.insert(m.clone(), refs);
    }
    assert_eq!(g[&a], BTreeSet::from([b.clone()]));
    assert_eq!(g[&b], BTreeSet::from([a.clone()]));
    assert_eq!(cycles(&g), vec![vec!["a".to_string(), "b".to_string()]]);
}

/// (file, name, lines) of every function longer than `MAX_FN_LINES`.
fn long_functions(file: &Path) -> Vec<(String, usize)> {
    let code = code_only(&std::fs::read_to_string(file).unwrap());
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let Some(at) = t.find("fn ") else { continue };
        let head = &t[..at];
        let is_fn = head.split_whitespace().all(|w| {
            matches!(w, "pub" | "const" | "async" | "unsafe" | "extern") || w.starts_with("pub(")
        });
        if !is_fn {
            continue;
        }
        let name: String = t[at + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // From the signature: the body opens at the first `{` before any `;`.
        let mut depth = 0i64;
        let mut opened = false;
        let mut end = None;
        'scan: for (j, line) in lines.iter().enumerate().skip(i) {
            for c in line.chars() {
                match c {
                    ';' if !opened => break 'scan,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => {
                        depth -= 1;
                        if opened && depth == 0 {
                            end = Some(j);
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
        if let Some(e) = end {
            let n = e - i + 1;
            if n > MAX_FN_LINES {
                out.push((name, n));
            }
        }
    }
    out
}

#[test]
fn files_and_functions_within_their_bounds_and_every_module_says_what_it_owns() {
    let mut problems = Vec::new();
    for dir in ["src", "controllers/src", "python/rust"] {
        for f in rust_files(&root().join(dir)) {
            let src = std::fs::read_to_string(&f).unwrap();
            let shown = f.strip_prefix(root()).unwrap().display().to_string();
            let n = src.lines().count();
            if n > MAX_FILE_LINES {
                problems.push(format!("{shown}: {n} lines"));
            }
            if !src.starts_with("//!") {
                problems.push(format!("{shown}: does not open with a //! line"));
            }
            for (name, lines) in long_functions(&f) {
                problems.push(format!("{shown}: fn {name} is {lines} lines"));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_function_length_check_measures_a_long_function() {
    let dir = std::env::temp_dir().join(format!("skyguide-layout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("long.rs");
    let body: String = (0..120)
        .map(|k| format!("    let x{k} = \"{{\";\n"))
        .collect();
    std::fs::write(
        &f,
        format!("//! x\npub fn long() {{\n{body}}}\nfn short() {{}}\n"),
    )
    .unwrap();
    assert_eq!(long_functions(&f), vec![("long".to_string(), 122)]);
    std::fs::remove_dir_all(&dir).unwrap();
}
