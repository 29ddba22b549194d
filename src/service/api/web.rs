//! The static dashboard: the directory `web/`, embedded in the binary so `shipevac serve`
//! works from any directory.

use axum::http::{HeaderValue, StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};
use include_dir::{Dir, include_dir};

use crate::service::errors::ApiError;

static WEB: Dir<'static> = include_dir!("$CARGO_MANIFEST_DIR/web");

fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next().unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" => "application/json",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "ico" => "image/x-icon",
        "woff2" => "font/woff2",
        "txt" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// The fallback: unknown `/api/…` paths get a JSON 404; other paths a file of `web/`,
/// `index.html` for `/` and for extension-less paths (client-side routes).
pub async fn serve(uri: Uri) -> Response {
    let path = uri.path();
    if path.starts_with("/api/") || path == "/api" {
        return ApiError::NoRoute(path.to_string()).into_response();
    }
    let rel = path.trim_start_matches('/');
    let file = if rel.is_empty() {
        WEB.get_file("index.html")
    } else {
        WEB.get_file(rel).or_else(|| {
            (!rel.rsplit('/').next().unwrap_or("").contains('.'))
                .then(|| WEB.get_file("index.html"))
                .flatten()
        })
    };
    match file {
        Some(f) => {
            let name = f.path().to_string_lossy();
            let mut resp = f.contents().into_response();
            let h = resp.headers_mut();
            h.insert(
                header::CONTENT_TYPE,
                HeaderValue::from_static(content_type(&name)),
            );
            h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
            resp
        }
        None => (StatusCode::NOT_FOUND, "not found").into_response(),
    }
}
