// /v1/tokens: scoped API tokens, created and revoked while the server runs (admin scope). The
// token is in the creation answer only; the store keeps its SHA-256 (api/access.hpp).
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

namespace sowsim::api {
namespace {

json token_json(const db::ApiTokenRecord& t) {
    json scopes = json::array();
    std::string ignored;
    if (auto s = parse_scopes(t.scopes, ignored))
        for (Scope one : {Scope::read, Scope::submit, Scope::admin, Scope::worker})
            if (*s & static_cast<Scopes>(one))
                scopes.push_back(to_string(one));
    return {{"id", t.id},
            {"name", t.name},
            {"scopes", scopes},
            {"created_at", rfc3339(t.created_at)},
            {"revoked_at", t.revoked_at ? json(rfc3339(*t.revoked_at)) : json(nullptr)}};
}

void create_token(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    const std::string name = r.str("name", true, 100).value_or("");
    std::optional<Scopes> scopes;
    if (const json* list = r.array("scopes", true, 4)) {
        std::string text;
        for (size_t i = 0; i < list->size(); ++i) {
            if (!(*list)[i].is_string())
                r.add_error(r.path("scopes") + "/" + std::to_string(i), "must be a string");
            else
                text.append(text.empty() ? "" : ",").append((*list)[i].get<std::string>());
        }
        std::string error;
        scopes = parse_scopes(text, error);
        if (!scopes && r.errors().empty())
            r.add_error(r.path("scopes"), error);
    }
    if (!r.finish(res))
        return;
    auto created = create_api_token(ctx.store, name, *scopes);
    if (!created)
        return send_error(res, created.error());
    json out = token_json(created->record);
    out["token"] = created->token;
    send_json(res, 201, out);
}

void list_tokens(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {}))
        return;
    auto tokens = ctx.store.list_api_tokens();
    if (!tokens)
        return send_error(res, tokens.error());
    json items = json::array();
    for (const auto& t : *tokens)
        items.push_back(token_json(t));
    send_json(res, 200, {{"items", std::move(items)}});
}

void revoke_token(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto done = ctx.store.revoke_api_token(req.matches[1].str());
    if (!done)
        return send_error(res, done.error());
    ctx.tokens.forget(); // this process stops honouring it now, not after its cache second
    send_json(res, 200, token_json(*done));
}

} // namespace

void add_token_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/tokens", Auth::admin, BodyKind::json_doc, "service/token_request",
                 "service/token",
                 "Create a scoped API token (read, submit, admin, worker); the answer holds the "
                 "token, which is not stored and cannot be shown again.",
                 "application/json", "", create_token, Success::created});
    t.push_back({"GET", "/v1/tokens", Auth::admin, BodyKind::none, "", "service/token_list",
                 "List the API tokens (ids, names, scopes, creation and revocation; never the "
                 "tokens).",
                 "application/json", "", list_tokens});
    t.push_back({"POST", "/v1/tokens/{id:tk_[0-9a-f]+}/revoke", Auth::admin, BodyKind::json_doc,
                 "service/cancel_request", "service/token",
                 "Revoke an API token: it stops working at once.", "application/json", "",
                 revoke_token});
}

} // namespace sowsim::api
