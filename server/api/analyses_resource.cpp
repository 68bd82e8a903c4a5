// /v1/analyses: response-surface analysis of a table the caller brings (doe::analyze_table_json).
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

namespace sowsim::api {
namespace {

void analyze(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!ctx.bridges.analyze_table)
        return send_problem(res,
                            Problem::of(ProblemCode::unsupported,
                                        "analyses need the doe module, absent from this build"));
    auto out = ctx.bridges.analyze_table(req.body);
    if (!out)
        return send_error(res, out.error());
    res.status = 200;
    res.set_content(*out, "application/json");
}

} // namespace

void add_analysis_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/analyses", Auth::client, BodyKind::json_doc,
                 "service/analysis_request", "service/analysis",
                 "Fit, ANOVA, reduced model and desirability optimum for a table of runs.",
                 "application/json", "", analyze});
}

} // namespace sowsim::api
