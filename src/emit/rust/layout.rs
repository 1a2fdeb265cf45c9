//! Layout of multi-line constructs (arrays, struct literals, signatures) by rustfmt's
//! default rules.

use super::*;

/// `head` + an array literal of `items` + `tail`, at `indent` columns: on one line if
/// it fits (and the items with their separators, without the brackets, are at most
/// `array_width`: rustfmt keeps `[self.g, self.m1, …, self.l3]`, 62 characters), else
/// filled line by line if all items are short (rustfmt ends a filled line one column
/// before `max_width`: a line of exactly 100 characters with its comma is broken),
/// else one item per line.
pub(super) fn array(head: &str, items: &[String], tail: &str, indent: usize) -> String {
    let one = format!("[{}]", items.join(", "));
    if one.len() - 2 <= ARRAY_WIDTH && indent + head.len() + one.len() + tail.len() <= MAX_WIDTH {
        return format!("{head}{one}{tail}");
    }
    let inner = " ".repeat(indent + 4);
    let mut out = format!("{head}[\n");
    if items.iter().all(|i| i.len() <= SHORT_ITEM_WIDTH) {
        let mut line = String::new();
        for item in items {
            if !line.is_empty() && inner.len() + line.len() + 1 + item.len() + 1 > MAX_WIDTH - 1 {
                out.push_str(&format!("{inner}{line}\n"));
                line.clear();
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(item);
            line.push(',');
        }
        out.push_str(&format!("{inner}{line}\n"));
    } else {
        for item in items {
            out.push_str(&format!("{inner}{item},\n"));
        }
    }
    out.push_str(&format!("{}]{tail}", " ".repeat(indent)));
    out
}

/// A struct literal `name { field: value, … }` at `indent` columns: on one line while
/// its fields fit in `struct_lit_width`, else one field per line.
pub(super) fn struct_literal(name: &str, fields: &[(String, String)], indent: usize) -> String {
    let body: Vec<String> = fields.iter().map(|(f, v)| format!("{f}: {v}")).collect();
    let one = body.join(", ");
    if fields.is_empty() {
        return format!("{name} {{}}");
    }
    if one.len() <= STRUCT_LIT_WIDTH && indent + name.len() + one.len() + 4 <= MAX_WIDTH {
        return format!("{name} {{ {one} }}");
    }
    let inner = " ".repeat(indent + 4);
    let lines: String = body.iter().map(|b| format!("{inner}{b},\n")).collect();
    format!("{name} {{\n{lines}{}}}", " ".repeat(indent))
}

/// A function signature up to its `{`: on one line if it fits, else one parameter per
/// line.
pub(super) fn signature(head: &str, params: &[String], ret: &str) -> String {
    let one = format!("{head}({}) -> {ret} {{", params.join(", "));
    if one.len() <= MAX_WIDTH {
        return one;
    }
    let lines: String = params.iter().map(|p| format!("    {p},\n")).collect();
    format!("{head}(\n{lines}) -> {ret} {{")
}
