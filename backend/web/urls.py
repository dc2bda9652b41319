from django.contrib.staticfiles.views import serve as serve_static
from django.urls import include, path, re_path

from web import views

urlpatterns = [
    path("", views.library, name="library"),
    path("upload/", views.upload, name="upload"),
    path("archives/", views.archives, name="archives"),
    path("captures/<uuid:capture_id>/", views.capture, name="capture"),
    path("notations/<uuid:notation_id>/", views.notation, name="notation"),
    path("primitives/", views.primitives, name="primitives"),
    path("symbols/suggest/", views.suggestions, name="suggestions"),
    path("symbols/<uuid:symbol_id>/", views.symbol, name="symbol"),
    # set_language: the language switch, kept in the django_language cookie (URLs unchanged)
    # browsers ask for /favicon.ico where a page names no icon (the API docs, a JSON answer)
    path("favicon.ico", views.favicon, name="favicon"),
    path("i18n/", include("django.conf.urls.i18n")),
    # The single-machine default serves its own static files (runserver without DEBUG);
    # in production the web server answers /static/ from STATIC_ROOT before Django.
    re_path(r"^static/(?P<path>.*)$", serve_static, {"insecure": True}),
]
