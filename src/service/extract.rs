//! Request extractors with the API's own errors: `ApiJson` (JSON bodies whose errors name
//! the field), and the bearer-token check.

use crate::error::FieldError;
use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde_json::error::Category;

use super::config::MAX_BODY_BYTES;
use super::errors::ApiError;
use super::state::AppState;

/// A JSON body. Syntax errors are 400 `malformed`; a value of the wrong type, a missing
/// or unknown field are 422 `invalid`; both name the field's path.
pub struct ApiJson<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for ApiJson<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, ApiError> {
        // Every body of this API is JSON and must say so: a form or `text/plain` post is
        // what a page on another origin can send without a CORS preflight.
        let declared = media_type(&req);
        if declared.as_deref() != Some("application/json") {
            return Err(ApiError::UnsupportedMediaType(format!(
                "the body must be sent as Content-Type: application/json (got {})",
                declared.map_or_else(|| "none".to_string(), |d| format!("{d:?}"))
            )));
        }
        let limit = MAX_BODY_BYTES;
        let bytes = Bytes::from_request(req, state).await.map_err(|e| {
            if e.status() == axum::http::StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::TooLarge(limit)
            } else {
                ApiError::Malformed {
                    message: e.body_text(),
                    field: None,
                }
            }
        })?;
        parse(&bytes).map(ApiJson)
    }
}

/// A query string's value for each of `known`, refusing (422, naming it) a parameter
/// given twice or one the route does not take: a misspelt `?replicaton=2` would
/// otherwise be ignored without a word.
pub fn query_values<'a, const N: usize>(
    params: &'a [(String, String)],
    known: [&str; N],
) -> Result<[Option<&'a str>; N], ApiError> {
    let mut out = [None; N];
    for (k, v) in params {
        let Some(i) = known.iter().position(|n| n == k) else {
            return Err(ApiError::invalid(
                k,
                format!(
                    "not a parameter of this route (it takes {})",
                    known.join(", ")
                ),
            ));
        };
        if out[i].replace(v.as_str()).is_some() {
            return Err(ApiError::invalid(k, "given more than once"));
        }
    }
    Ok(out)
}

/// The media type a request declares, lower case, without parameters.
pub fn media_type(req: &Request) -> Option<String> {
    req.headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|v| {
            v.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        })
}

/// Parse a JSON document into `T`, with the API's errors. Anything after the document
/// but white space is refused (400): a body is one JSON value.
pub fn parse<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let de = &mut serde_json::Deserializer::from_slice(bytes);
    let value = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let text = inner.to_string();
        // serde_path_to_error marks a position it could not name with `?`.
        let path = path
            .trim_end_matches(".?")
            .trim_end_matches('?')
            .to_string();
        let mut field = (!path.is_empty() && path != ".").then(|| path.clone());
        // Name a missing or repeated field itself, not its parent (an unknown field's
        // path already ends with it).
        if let Some(rest) = text
            .strip_prefix("missing field `")
            .or_else(|| text.strip_prefix("duplicate field `"))
            && let Some(name) = rest.split('`').next()
        {
            field = Some(match &field {
                Some(p) => format!("{p}.{name}"),
                None => name.to_string(),
            });
        }
        match inner.classify() {
            // A wrong type for the whole body is named `$`, the root (JSONPath).
            Category::Data => {
                ApiError::Invalid(FieldError::new(field.unwrap_or_else(|| "$".into()), text))
            }
            Category::Syntax | Category::Eof | Category::Io => {
                let message = match &field {
                    Some(f) => format!("{f}: {text}"),
                    None => text,
                };
                ApiError::Malformed { message, field }
            }
        }
    })?;
    de.end().map_err(|e| ApiError::Malformed {
        message: format!("data after the JSON body: {e}"),
        field: None,
    })?;
    Ok(value)
}

/// Middleware: with a token file, mutating requests (and reads, when closed) need
/// `Authorization: Bearer TOKEN`. Health and metrics stay open for probes.
pub async fn require_token(
    axum::extract::State(state): axum::extract::State<AppState>,
    req: Request,
    next: Next,
) -> Response {
    let Some(tokens) = &state.config.tokens else {
        return next.run(req).await;
    };
    let path = req.uri().path();
    let open_path = path == "/api/v1/health" || path == "/metrics" || !path.starts_with("/api/");
    let read = matches!(*req.method(), Method::GET | Method::HEAD | Method::OPTIONS);
    let needs = !open_path && (!read || state.config.protect_reads);
    if needs {
        let given = req
            .headers()
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(bearer_token);
        let ok = given.is_some_and(|g| tokens.iter().any(|t| constant_time_eq(t, g)));
        if !ok {
            return ApiError::Unauthorized.into_response();
        }
    }
    next.run(req).await
}

/// The token of an `Authorization: Bearer TOKEN` header; the scheme is case-insensitive
/// (RFC 7235 §2.1), so `bearer` and `BEARER` work too.
pub fn bearer_token(value: &str) -> Option<&str> {
    let (scheme, token) = value.trim().split_once(' ')?;
    scheme
        .eq_ignore_ascii_case("bearer")
        .then(|| token.trim())
        .filter(|t| !t.is_empty())
}

fn constant_time_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}
