//! The parameters' descriptions, read from the doc comments of the scenario's structs (the
//! scenario file format's one description of every key): `$OUT_DIR/key_docs.rs` holds
//! `KEY_DOCS`, (dotted key, first sentence of its doc comment), for every `[section].key`
//! whose section is a field of `Scenario`.

use std::collections::HashMap;
use std::fmt::Write;

const SOURCES: [&str; 3] = [
    "../flpec-sim/src/scenario/mod.rs",
    "../flpec-sim/src/scenario/schema.rs",
    "../flpec-model/src/params.rs",
];

/// Every `pub struct Name { /// doc  pub field: Type, ... }` in `text`: name -> [(field, type,
/// doc)].
fn structs(text: &str, out: &mut HashMap<String, Vec<(String, String, String)>>) {
    let mut current: Option<String> = None;
    let mut doc = String::new();
    for line in text.lines() {
        let l = line.trim();
        if let Some(rest) = l.strip_prefix("pub struct ") {
            if let Some(name) = rest.strip_suffix(" {") {
                current = Some(name.trim().to_string());
                out.entry(name.trim().to_string()).or_default();
            }
            doc.clear();
            continue;
        }
        let Some(name) = current.clone() else {
            continue;
        };
        if l == "}" {
            current = None;
        } else if let Some(d) = l.strip_prefix("///") {
            doc.push(' ');
            doc.push_str(d.trim());
        } else if let Some(f) = l.strip_prefix("pub ") {
            if let Some((field, ty)) = f.split_once(':') {
                let ty = ty.trim().trim_end_matches(',').to_string();
                out.entry(name).or_default().push((
                    field.trim().to_string(),
                    ty,
                    doc.trim().to_string(),
                ));
            }
            doc.clear();
        } else if !l.starts_with("#[") {
            doc.clear();
        }
    }
}

/// The first sentence, in plain text.
fn sentence(doc: &str) -> String {
    let doc = doc.replace("\\[", "[").replace("\\]", "]").replace('`', "");
    let mut end = doc.len();
    let mut from = 0;
    while let Some(i) = doc[from..].find(". ").map(|i| i + from) {
        if !(doc[..i].ends_with("e.g") || doc[..i].ends_with("i.e")) {
            end = i + 1;
            break;
        }
        from = i + 2;
    }
    doc[..end].trim().to_string()
}

fn main() {
    let mut all = HashMap::new();
    for s in SOURCES {
        println!("cargo:rerun-if-changed={s}");
        if let Ok(text) = std::fs::read_to_string(s) {
            structs(&text, &mut all);
        }
    }
    let mut code = String::from("/// (dotted key, its doc comment's first sentence).\npub const KEY_DOCS: &[(&str, &str)] = &[\n");
    if let Some(sections) = all.get("Scenario") {
        for (section, ty, _) in sections {
            for (field, _, doc) in all.get(ty.as_str()).into_iter().flatten() {
                if !doc.is_empty() {
                    let _ = writeln!(
                        code,
                        "    ({:?}, {:?}),",
                        format!("{section}.{field}"),
                        sentence(doc)
                    );
                }
            }
        }
    }
    code.push_str("];\n");
    let out =
        std::path::Path::new(&std::env::var("OUT_DIR").unwrap_or_default()).join("key_docs.rs");
    if let Err(e) = std::fs::write(&out, code) {
        println!("cargo:warning=cannot write {}: {e}", out.display());
    }
}
