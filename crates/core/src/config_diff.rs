//! Where two resolved configs differ: how a resume names the key that changed.

/// The first key path at which two resolved configs differ (`tune.optimizer.population`),
/// or `None` if they are equal.
pub fn first_difference(a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    None => return Some(k.clone()),
                    Some(vb) => {
                        if let Some(rest) = first_difference(va, vb) {
                            return Some(join_path(k, &rest));
                        }
                    }
                }
            }
            y.keys().find(|k| !x.contains_key(*k)).cloned()
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(rest) = first_difference(va, vb) {
                    return Some(join_path(&format!("[{i}]"), &rest));
                }
            }
            (x.len() != y.len()).then(|| format!("[{}]", x.len().min(y.len())))
        }
        _ => (a != b).then(String::new),
    }
}

fn join_path(head: &str, rest: &str) -> String {
    match (rest.is_empty(), rest.starts_with('[')) {
        (true, _) => head.to_string(),
        (false, true) => format!("{head}{rest}"),
        (false, false) => format!("{head}.{rest}"),
    }
}
