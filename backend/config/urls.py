from django.contrib import admin
from django.urls import include, path
from drf_spectacular.views import SpectacularAPIView, SpectacularSwaggerView

from accounts.views import LoginView, TokenView, admin_login

urlpatterns = [
    path("admin/login/", admin_login, name="admin-login"),  # throttled like the others
    path("admin/", admin.site.urls),
    path("api/schema/", SpectacularAPIView.as_view(), name="schema"),
    # Swagger UI from our static files (drf-spectacular-sidecar), inside the site's page
    path(
        "api/docs/",
        SpectacularSwaggerView.as_view(url_name="schema", template_name="web/api_docs.html"),
        name="api-docs",
    ),
    path("api/auth/token/", TokenView.as_view(), name="api-token"),
    path("api/", include("archive.urls")),
    path("api/", include("symbols.urls")),
    path("api/", include("notations.urls")),
    path("api/", include("exchange.urls")),
    # the login form with the sign-in throttles; the rest of Django's account pages as they are
    path("accounts/login/", LoginView.as_view(), name="login"),
    path("accounts/", include("django.contrib.auth.urls")),
    path("", include("web.urls")),
]

# Under /api/ Django's own error pages answer in the API's JSON error shape.
handler400 = "archive.errors.bad_request"
handler404 = "archive.errors.not_found"
handler500 = "archive.errors.server_error"
