//! Plain JavaScript objects and arrays from Rust values.

use wasm_bindgen::JsValue;

use crate::tables::Table;

/// `{key: value, …}`.
pub fn object(pairs: &[(&str, JsValue)]) -> JsValue {
    let object = js_sys::Object::new();
    for (key, value) in pairs {
        // Setting a property on a fresh plain object cannot fail.
        let _ = js_sys::Reflect::set(&object, &JsValue::from_str(key), value);
    }
    object.into()
}

/// `[value, …]`.
pub fn array(values: impl IntoIterator<Item = JsValue>) -> js_sys::Array {
    values.into_iter().collect()
}

/// A table as `{id, title, columns, rows, note}`.
pub fn table(table: &Table) -> JsValue {
    let strings = |cells: &[String]| -> JsValue { array(cells.iter().map(|c| JsValue::from_str(c))).into() };
    object(&[
        ("id", table.id.into()),
        ("title", table.title.as_str().into()),
        ("columns", strings(&table.columns)),
        ("rows", array(table.rows.iter().map(|row| strings(row))).into()),
        ("note", table.note.as_deref().map_or(JsValue::NULL, JsValue::from_str)),
        ("section", table.section.into()),
    ])
}
