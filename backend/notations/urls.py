from django.urls import include, path
from rest_framework.routers import DefaultRouter

from notations import views

router = DefaultRouter()
router.register("notations", views.NotationViewSet, basename="notation")

urlpatterns = [path("", include(router.urls))]
