//! Dotted paths into TOML tables: read, set (creating the tables on the way) and deep merge.

use toml::{Table, Value};

/// The value at `a.b.c`, if every table on the way exists.
pub fn get_path<'a>(t: &'a Table, path: &str) -> Option<&'a Value> {
    let mut parts = path.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// Set `a.b.c` = `v`, creating (or replacing non-table values by) tables on the way.
pub fn set_path(t: &mut Table, path: &str, v: Value) {
    let parts: Vec<&str> = path.split('.').collect();
    let (last, heads) = parts.split_last().expect("a path has at least one part");
    let mut cur = t;
    for h in heads {
        let entry = cur
            .entry(h.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        if !entry.is_table() {
            *entry = Value::Table(Table::new());
        }
        cur = entry.as_table_mut().expect("made a table above");
    }
    cur.insert(last.to_string(), v);
}

/// Merge `from` into `into`: tables recursively, every other value replaced.
pub fn merge(into: &mut Table, from: &Table) {
    for (k, v) in from {
        match (into.get_mut(k), v) {
            (Some(Value::Table(a)), Value::Table(b)) => merge(a, b),
            _ => {
                into.insert(k.clone(), v.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_and_merge() {
        let mut t = Table::new();
        set_path(&mut t, "capillary.update_interval", Value::Integer(2000));
        set_path(&mut t, "capillary.lattice", Value::Integer(1001));
        assert_eq!(
            get_path(&t, "capillary.update_interval"),
            Some(&Value::Integer(2000))
        );
        let mut over = Table::new();
        set_path(&mut over, "capillary.lattice", Value::Integer(4001));
        merge(&mut t, &over);
        assert_eq!(
            get_path(&t, "capillary.lattice"),
            Some(&Value::Integer(4001))
        );
        assert_eq!(
            get_path(&t, "capillary.update_interval"),
            Some(&Value::Integer(2000))
        );
        assert_eq!(get_path(&t, "capillary.nothing"), None);
    }
}
