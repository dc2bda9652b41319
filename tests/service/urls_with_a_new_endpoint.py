"""The site's URLs plus one endpoint nobody classified (test_security proves it is caught)."""

from django.http import JsonResponse
from django.urls import path

from config.urls import urlpatterns as site

urlpatterns = [
    *site,
    path(
        "api/unclassified-things/<uuid:pk>/",
        lambda request, pk: JsonResponse({}),
        name="unclassified-thing",
    ),
]
