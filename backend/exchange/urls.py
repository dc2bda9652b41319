from django.urls import include, path
from rest_framework.routers import DefaultRouter

from exchange import views

router = DefaultRouter(trailing_slash=True)
router.include_root_view = False
router.register("exports", views.ExportViewSet, basename="export")
router.register("imports", views.ImportViewSet, basename="import")

urlpatterns = [
    path("archive-schema/", views.ArchiveSchemaView.as_view(), name="archive-schema"),
    path("", include(router.urls)),
]
