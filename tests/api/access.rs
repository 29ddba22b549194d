//! Who may call what: bearer tokens, and what a page on another origin can and cannot
//! make the service do.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_a_token_mutations_need_it_and_reads_stay_open() {
    let app = spawn_with(Opts {
        workers: 0,
        tokens: Some(vec!["s3cret".into()]),
        ..Opts::default()
    })
    .await;
    let (s, b) = app.post("/api/v1/scenarios", &tiny(1)).await;
    assert_eq!((s, b["error"].as_str()), (401, Some("unauthorized")));
    let r = app
        .client
        .post(app.url("/api/v1/scenarios"))
        .bearer_auth("wrong")
        .json(&tiny(1))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 401);
    let r = app
        .client
        .post(app.url("/api/v1/scenarios"))
        .bearer_auth("s3cret")
        .json(&tiny(1))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(app.get(&format!("/api/v1/jobs/{id}")).await.0, 200);
    assert_eq!(app.delete(&format!("/api/v1/jobs/{id}")).await.0, 401);
    assert_eq!(app.get("/api/v1/health").await.0, 200);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn browser_safety_json_only_no_cors_case_insensitive_bearer_no_trailing_data() {
    let app = spawn_with(Opts {
        workers: 0,
        tokens: Some(vec!["s3cret".into()]),
        ..Opts::default()
    })
    .await;
    let post = |ct: Option<&'static str>, auth: &'static str, body: String| {
        let mut r = app
            .client
            .post(app.url("/api/v1/scenarios"))
            .header("authorization", auth)
            .header("origin", "https://evil.example")
            .body(body);
        if let Some(ct) = ct {
            r = r.header("content-type", ct);
        }
        r.send()
    };
    // A page elsewhere can send text/plain or a form without a preflight: refused.
    for ct in [
        Some("text/plain"),
        Some("application/x-www-form-urlencoded"),
        None,
    ] {
        let r = post(ct, "Bearer s3cret", tiny(1).to_string())
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), 415, "{ct:?}");
        assert!(r.headers().get("access-control-allow-origin").is_none());
        let b: Value = r.json().await.unwrap();
        assert_eq!(b["error"], "unsupported_media_type");
    }
    // The scheme is case-insensitive (RFC 7235); charset parameters are fine.
    let r = post(
        Some("application/json; charset=utf-8"),
        "bearer s3cret",
        tiny(1).to_string(),
    )
    .await
    .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    assert!(r.headers().get("access-control-allow-origin").is_none());
    // Data after the JSON body.
    let r = post(
        Some("application/json"),
        "BEARER s3cret",
        format!("{} {{\"more\": 1}}", tiny(1)),
    )
    .await
    .unwrap();
    assert_eq!(r.status().as_u16(), 400);
    assert_eq!(r.json::<Value>().await.unwrap()["error"], "malformed");
    // A preflight from another origin gets no permission.
    let r = app
        .client
        .request(reqwest::Method::OPTIONS, app.url("/api/v1/scenarios"))
        .header("origin", "https://evil.example")
        .header("access-control-request-method", "POST")
        .send()
        .await
        .unwrap();
    assert!(r.headers().get("access-control-allow-origin").is_none());
    app.stop().await;
}
