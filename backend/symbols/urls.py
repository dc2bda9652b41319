from django.urls import include, path, re_path
from rest_framework.routers import SimpleRouter

from symbols import views

router = SimpleRouter()
router.register("symbols", views.SymbolViewSet, basename="symbol")
router.register("suggestions", views.SuggestionViewSet, basename="suggestion")

urlpatterns = [
    re_path(views.SIMILAR_ROUTE, views.SimilarView.as_view(), name="primitive-similar"),
    path("", include(router.urls)),
]
